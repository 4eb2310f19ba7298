#include "io/view_requests.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cstdlib>

namespace telewalk::io {

bool parseViewNumber(const std::string& text, double lo, double hi, double& out) {
  if (text.empty() || text.size() > 32) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

bool isEstopBody(std::string_view body) {
  constexpr std::string_view kBody = "{\"estop\":true}";
  std::size_t matched = 0;
  for (char ch : body) {
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    if (matched == kBody.size() || ch != kBody[matched]) return false;
    ++matched;
  }
  return matched == kBody.size();
}

std::string parsePageReport(const QueryParams& params, ViewPageReport& out) {
  if (params.empty()) return "expected query parameters latency_p50_ms, latency_p99_ms, latency_samples, eye_fps";
  ViewPageReport r = out;
  for (const auto& [key, value] : params) {
    double v = 0;
    bool ok = false;
    if (key == "latency_p50_ms") ok = parseViewNumber(value, 0, 1e5, r.latency_p50_ms);
    else if (key == "latency_p99_ms") ok = parseViewNumber(value, 0, 1e5, r.latency_p99_ms);
    else if (key == "eye_fps") ok = parseViewNumber(value, 0, 1e4, r.eye_fps);
    else if (key == "latency_samples") {
      ok = parseViewNumber(value, 0, 1e9, v) && v == std::floor(v);
      r.latency_samples = static_cast<long>(v);
    } else {
      return fmt::format("unknown key '{}'", key.substr(0, 40));
    }
    if (!ok) return fmt::format("{}: expected a finite number in range, got '{}'", key, value.substr(0, 40));
  }
  ++r.reports;
  out = r;
  return {};
}

namespace {
const std::string* find(const QueryParams& params, std::string_view key) {
  for (const auto& [k, v] : params)
    if (k == key) return &v;
  return nullptr;
}
}  // namespace

std::string parseReplayWindow(const QueryParams& params, ReplayWindow& w) {
  double from = 0, count = 500;
  if (const std::string* v = find(params, "from"); v && !parseViewNumber(*v, 0, 1e9, from))
    return "from: expected a frame index >= 0";
  if (const std::string* v = find(params, "count"); v && !parseViewNumber(*v, 1, 1e9, count))
    return "count: expected a number of frames >= 1";
  w.from = static_cast<long>(from);
  w.count = static_cast<long>(count);
  return {};
}

std::string parseEventFrames(const QueryParams& params, long& frames) {
  frames = -1;
  const std::string* v = find(params, "frames");
  if (!v) return {};
  double n = 0;
  // strtol used to take "abc" as 0 and "-5" as -5 (a stream without end).
  if (!parseViewNumber(*v, 1, 1e9, n) || n != std::floor(n)) return "frames: expected a whole number of frames >= 1";
  frames = static_cast<long>(n);
  return {};
}

}  // namespace telewalk::io
