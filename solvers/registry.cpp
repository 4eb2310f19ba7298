#include "solvers/registry.hpp"

#include "solvers/active_set_solver.hpp"
#include "solvers/ceres_solver.hpp"
#include "solvers/ipopt_solver.hpp"
#include "solvers/nlopt_solver.hpp"

#include <mutex>
#include <stdexcept>
#include <utility>

namespace telewalk::qp {

namespace {

struct Entry {
  std::string_view name;
  std::unique_ptr<QpSolver> (*factory)(const SolverSettings&);
};

// One line per backend.
constexpr Entry kRegistry[] = {
    {"active-set", &makeFromSettings<QpSolver, ActiveSetSolver>},
    {"ipopt", &makeFromSettings<QpSolver, IpoptSolver>},
    {"nlopt-slsqp", &makeFromSettings<QpSolver, NloptSlsqpSolver>},
    {"ceres", &makeFromSettings<QpSolver, CeresQpSolver>},
};

// Backends added at run time by registerSolver(), after the built-in table.
struct Added {
  std::mutex mutex;
  std::vector<std::pair<std::string, SolverFactory>> entries;
};
Added& added() {
  static Added a;
  return a;
}

}  // namespace

std::unique_ptr<QpSolver> makeSolver(std::string_view name, const SolverSettings& settings) {
  for (const Entry& e : kRegistry) {
    if (e.name == name) return e.factory(settings);
  }
  SolverFactory factory;
  {
    std::lock_guard<std::mutex> lock(added().mutex);
    for (const auto& [n, f] : added().entries)
      if (n == name) factory = f;
  }
  if (factory) {
    std::unique_ptr<QpSolver> s = factory(settings);
    if (!s) throw std::invalid_argument("QP solver \"" + std::string(name) + "\": its factory returned no solver");
    return s;
  }
  std::string known;
  for (const std::string& n : registeredSolvers()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown QP solver \"" + std::string(name) + "\" (known: " + known + ")");
}

std::vector<std::string> registeredSolvers() {
  std::vector<std::string> names;
  for (const Entry& e : kRegistry) names.emplace_back(e.name);
  std::lock_guard<std::mutex> lock(added().mutex);
  for (const auto& entry : added().entries) names.push_back(entry.first);
  return names;
}

void registerSolver(std::string_view name, SolverFactory factory) {
  const bool well_formed = !name.empty() && name.size() <= 64 &&
                           name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_") ==
                               std::string_view::npos;
  if (!well_formed)
    throw std::invalid_argument("QP solver name \"" + std::string(name) +
                                "\": expected 1-64 letters, digits, '-' or '_'");
  if (!factory) throw std::invalid_argument("QP solver \"" + std::string(name) + "\": empty factory");
  for (const Entry& e : kRegistry)
    if (e.name == name) throw std::invalid_argument("QP solver \"" + std::string(name) + "\" is built in");
  std::lock_guard<std::mutex> lock(added().mutex);
  for (const auto& entry : added().entries)
    if (entry.first == name) throw std::invalid_argument("QP solver \"" + std::string(name) + "\" is already registered");
  added().entries.emplace_back(std::string(name), std::move(factory));
}

}  // namespace telewalk::qp
