#pragma once
/// @file solver_settings.hpp
/// Backend settings as plain data (solvers/ must not depend on toml++): a map from key to a value of
/// type double, int64, bool or string. Each backend's `Options::fromSettings()` reads it with a
/// `SettingsReader`, which rejects unknown keys, wrong types and out-of-range values with a message
/// that names the key, the value and the violated bound.

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace telewalk::qp {

using SettingValue = std::variant<double, std::int64_t, bool, std::string>;
using SolverSettings = std::map<std::string, SettingValue, std::less<>>;

/// "double", "int", "bool" or "string".
std::string_view typeName(const SettingValue& value);
/// The value as text, e.g. "1e-09", "200", "true", "\"abc\"".
std::string toString(const SettingValue& value);

/// Reads typed, range-checked fields out of SolverSettings and collects the first error.
/// Usage: `SettingsReader r(settings, "active-set"); r.read("max_iterations", o.max_iterations, 1,
/// 1'000'000); ... return r.finish(error);` — finish() also rejects keys nobody read.
class SettingsReader {
 public:
  SettingsReader(const SolverSettings& settings, std::string_view backend);

  /// A double in [lo, hi]; an int64 value is accepted and converted.
  void read(std::string_view key, double& out, double lo, double hi);
  /// An integer in [lo, hi] (an integral double such as 200.0 is accepted too).
  void read(std::string_view key, int& out, std::int64_t lo, std::int64_t hi);
  void read(std::string_view key, bool& out);
  /// A string that must be one of `allowed` (empty = any).
  void read(std::string_view key, std::string& out, const std::vector<std::string>& allowed = {});

  /// Returns true if everything was valid and every key was known; else writes the first error
  /// ("<backend>: <key> ...") into *error (if not null) and returns false.
  bool finish(std::string* error);

 private:
  const SettingValue* take(std::string_view key);
  void fail(std::string message);

  const SolverSettings& settings_;
  std::string backend_;
  std::vector<std::string> known_;
  std::string error_;
};

/// A registry entry's factory: `Solver` made from its `Options::fromSettings(settings, &error)`, as a
/// `Base` (qp::QpSolver, nlp::NlpSolver). @throws std::invalid_argument with the reader's message.
template <class Base, class Solver>
std::unique_ptr<Base> makeFromSettings(const SolverSettings& settings) {
  std::string error;
  auto options = Solver::Options::fromSettings(settings, &error);
  if (!options) throw std::invalid_argument(error);
  return std::make_unique<Solver>(*options);
}

}  // namespace telewalk::qp
