#include "control/solver_config.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <toml++/toml.h>

#include "io/config.hpp"
#include "solvers/registry.hpp"

namespace telewalk::control {

qp::SolverSettings solverSettingsFromConfig(const io::ConfigTable& table) {
  qp::SolverSettings out;
  for (const auto& [k, node] : table.raw()) {
    const std::string key(k.str());
    if (auto d = node.value_exact<double>())
      out[key] = *d;
    else if (auto i = node.value_exact<int64_t>())
      out[key] = *i;
    else if (auto b = node.value_exact<bool>())
      out[key] = *b;
    else if (auto s = node.value_exact<std::string>())
      out[key] = *s;
    else
      table.fail(key, "expected a number, boolean or string");
  }
  return out;
}

std::unique_ptr<qp::QpSolver> makeSolverFromConfig(const io::ConfigTable& table, const std::string& name_override,
                                                   const std::string& override_option) {
  const std::string name = name_override.empty() ? table.getString("name") : name_override;
  bool known = false;
  for (const auto& n : qp::registeredSolvers()) known = known || n == name;
  if (!known) {
    std::string list;
    for (const auto& n : qp::registeredSolvers()) list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", n);
    const std::string why = fmt::format("unknown solver \"{}\" (known: {})", name, list);
    if (!name_override.empty()) throw io::ConfigError("", 0, 0, override_option, why);
    table.fail("name", why);
  }
  for (const std::string& key : table.keys()) {
    if (key == "name") continue;
    known = false;
    for (const auto& n : qp::registeredSolvers()) known = known || n == key;
    if (!known) table.fail(key, "unknown key (expected \"name\" or a solver's settings table)");
  }
  qp::SolverSettings settings;
  std::optional<io::ConfigTable> sub;
  if (table.has(name)) {
    sub = table.table(name);
    settings = solverSettingsFromConfig(*sub);
  }
  try {
    return qp::makeSolver(name, settings);
  } catch (const std::invalid_argument& e) {
    // The backend names the key first ("<backend>: <key> ..."): point at its line when we can.
    const std::string what = e.what();
    if (sub)
      for (const std::string& key : sub->keys())
        if (what.find(key) != std::string::npos) sub->fail(key, what);
    table.fail(name, what);
  }
}

}  // namespace telewalk::control
