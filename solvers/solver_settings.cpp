#include "solvers/solver_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace telewalk::qp {

std::string_view typeName(const SettingValue& value) {
  switch (value.index()) {
    case 0: return "double";
    case 1: return "int";
    case 2: return "bool";
    default: return "string";
  }
}

std::string toString(const SettingValue& value) {
  if (const auto* d = std::get_if<double>(&value)) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", *d);
    return buffer;
  }
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(value) + "\"";
}

SettingsReader::SettingsReader(const SolverSettings& settings, std::string_view backend)
    : settings_(settings), backend_(backend) {}

const SettingValue* SettingsReader::take(std::string_view key) {
  known_.emplace_back(key);
  auto it = settings_.find(key);
  return it == settings_.end() ? nullptr : &it->second;
}

void SettingsReader::fail(std::string message) {
  if (error_.empty()) error_ = backend_ + ": " + std::move(message);
}

namespace {
std::string num(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}
}  // namespace

void SettingsReader::read(std::string_view key, double& out, double lo, double hi) {
  const SettingValue* v = take(key);
  if (v == nullptr) return;
  double value = 0.0;
  if (const auto* d = std::get_if<double>(v)) {
    value = *d;
  } else if (const auto* i = std::get_if<std::int64_t>(v)) {
    value = static_cast<double>(*i);
  } else {
    fail(std::string(key) + ": expected a number, got " + std::string(typeName(*v)) + " " + toString(*v));
    return;
  }
  if (std::isnan(value) || value < lo || value > hi) {
    fail(std::string(key) + ": expected a value in [" + num(lo) + ", " + num(hi) + "], got " + num(value));
    return;
  }
  out = value;
}

void SettingsReader::read(std::string_view key, int& out, std::int64_t lo, std::int64_t hi) {
  const SettingValue* v = take(key);
  if (v == nullptr) return;
  std::int64_t value = 0;
  if (const auto* i = std::get_if<std::int64_t>(v)) {
    value = *i;
  } else if (const auto* d = std::get_if<double>(v); d != nullptr && std::floor(*d) == *d &&
                                                       std::abs(*d) < 9e15) {
    value = static_cast<std::int64_t>(*d);
  } else {
    fail(std::string(key) + ": expected an integer, got " + std::string(typeName(*v)) + " " + toString(*v));
    return;
  }
  if (value < lo || value > hi) {
    fail(std::string(key) + ": expected an integer in [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "], got " + std::to_string(value));
    return;
  }
  out = static_cast<int>(value);
}

void SettingsReader::read(std::string_view key, bool& out) {
  const SettingValue* v = take(key);
  if (v == nullptr) return;
  if (const auto* b = std::get_if<bool>(v)) {
    out = *b;
  } else {
    fail(std::string(key) + ": expected a bool, got " + std::string(typeName(*v)) + " " + toString(*v));
  }
}

void SettingsReader::read(std::string_view key, std::string& out, const std::vector<std::string>& allowed) {
  const SettingValue* v = take(key);
  if (v == nullptr) return;
  const auto* s = std::get_if<std::string>(v);
  if (s == nullptr) {
    fail(std::string(key) + ": expected a string, got " + std::string(typeName(*v)) + " " + toString(*v));
    return;
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(std::string(key) + ": expected one of {" + list + "}, got \"" + *s + "\"");
    return;
  }
  out = *s;
}

bool SettingsReader::finish(std::string* error) {
  for (const auto& [key, value] : settings_) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      fail("unknown key \"" + key + "\" (known keys: " + list + ")");
      break;
    }
  }
  if (error_.empty()) return true;
  if (error != nullptr) *error = error_;
  return false;
}

}  // namespace telewalk::qp
