#include "solvers/registry.hpp"

#include "solvers/active_set_solver.hpp"
#include "solvers/ceres_solver.hpp"
#include "solvers/ipopt_solver.hpp"
#include "solvers/nlopt_solver.hpp"

#include <stdexcept>

namespace telewalk::qp {

namespace {

template <typename Solver>
std::unique_ptr<QpSolver> create(const SolverSettings& settings) {
  std::string error;
  auto options = Solver::Options::fromSettings(settings, &error);
  if (!options) throw std::invalid_argument(error);
  return std::make_unique<Solver>(*options);
}

struct Entry {
  std::string_view name;
  std::unique_ptr<QpSolver> (*factory)(const SolverSettings&);
};

// One line per backend.
constexpr Entry kRegistry[] = {
    {"active-set", &create<ActiveSetSolver>},
    {"ipopt", &create<IpoptSolver>},
    {"nlopt-slsqp", &create<NloptSlsqpSolver>},
    {"ceres", &create<CeresQpSolver>},
};

}  // namespace

std::unique_ptr<QpSolver> makeSolver(std::string_view name, const SolverSettings& settings) {
  for (const Entry& e : kRegistry) {
    if (e.name == name) return e.factory(settings);
  }
  std::string known;
  for (const Entry& e : kRegistry) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("unknown QP solver \"" + std::string(name) + "\" (known: " + known + ")");
}

std::vector<std::string> registeredSolvers() {
  std::vector<std::string> names;
  for (const Entry& e : kRegistry) names.emplace_back(e.name);
  return names;
}

}  // namespace telewalk::qp
