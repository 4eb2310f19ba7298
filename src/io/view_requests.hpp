#pragma once
// What the view server reads from a browser, parsed without the HTTP library: the e-stop body, the
// operator page's report and the replay window's query. Each returns an empty string when the request
// is good and else the reason for the 400 (the fuzz target tests/fuzz/view_requests_fuzz.cpp drives
// these, as cpp-httplib hands them over: the body as bytes, the query as decoded key/value pairs).
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace telewalk::io {

/// What the operator page reports (POST /report): head command -> eye frame latency and the eye rate.
struct ViewPageReport {
  double latency_p50_ms = std::nan(""), latency_p99_ms = std::nan("");
  long latency_samples = 0;
  double eye_fps = std::nan("");
  long reports = 0;  ///< accepted POSTs
};

/// A whole-string number, finite and in [lo, hi] (at most 32 characters); false otherwise.
bool parseViewNumber(const std::string& text, double lo, double hi, double& out);

/// POST /estop: exactly {"estop": true}, whitespace aside (a stop must not come from a stray POST).
bool isEstopBody(std::string_view body);

using QueryParams = std::vector<std::pair<std::string, std::string>>;

/// POST /report's query into `r` (unchanged on error): every key known, every value in range.
std::string parsePageReport(const QueryParams& params, ViewPageReport& r);

/// GET /replay?from=F&count=C: the first frame index and how many (at most 500 per answer are sent).
struct ReplayWindow {
  long from = 0, count = 500;
};
std::string parseReplayWindow(const QueryParams& params, ReplayWindow& w);

/// GET /events?frames=N: how many frames the stream sends before it ends (-1: until the client
/// leaves). N is a whole number in [1, 1e9].
std::string parseEventFrames(const QueryParams& params, long& frames);

}  // namespace telewalk::io
