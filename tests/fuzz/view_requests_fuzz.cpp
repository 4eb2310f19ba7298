// libFuzzer target: what the view server reads from a browser (io/view_requests.hpp). Input: one
// selector byte (POST /estop body, POST /report query, GET /replay query, GET /events query), then
// the body, or a query split at '&' and '=' into key/value pairs as cpp-httplib hands them over.
// Whatever the bytes: only the exact e-stop body stops, and every accepted value is finite and in range.
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/view_requests.hpp"

namespace {

telewalk::io::QueryParams split(const std::string& q) {
  telewalk::io::QueryParams out;
  std::size_t start = 0;
  while (start <= q.size() && out.size() < 64) {
    std::size_t end = q.find('&', start);
    if (end == std::string::npos) end = q.size();
    const std::string item = q.substr(start, end - start);
    const std::size_t eq = item.find('=');
    out.emplace_back(item.substr(0, eq), eq == std::string::npos ? std::string() : item.substr(eq + 1));
    start = end + 1;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace telewalk::io;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case 0: {
      if (isEstopBody(text)) {
        std::string stripped;
        for (char ch : text)
          if (!std::isspace(static_cast<unsigned char>(ch))) stripped += ch;
        if (stripped != "{\"estop\":true}") std::abort();  // a stop from another body
      }
      break;
    }
    case 1: {
      ViewPageReport r;
      const ViewPageReport before = r;
      if (parsePageReport(split(text), r).empty()) {
        if (r.reports != before.reports + 1) std::abort();
        auto in = [](double v, double hi) { return std::isnan(v) || (std::isfinite(v) && v >= 0 && v <= hi); };
        if (!in(r.latency_p50_ms, 1e5) || !in(r.latency_p99_ms, 1e5) || !in(r.eye_fps, 1e4) || r.latency_samples < 0)
          std::abort();
      } else if (r.reports != before.reports) {
        std::abort();  // refused but changed
      }
      break;
    }
    case 2: {
      ReplayWindow w;
      if (parseReplayWindow(split(text), w).empty() && (w.from < 0 || w.count < 1)) std::abort();
      break;
    }
    default: {
      long frames = 0;
      if (parseEventFrames(split(text), frames).empty() && frames != -1 && frames < 1) std::abort();
      break;
    }
  }
  return 0;
}
