#include "solvers/nlp/ipopt_nlp_solver.hpp"
#include "solvers/nlp/nlopt_nlp_solver.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/sqp_solver.hpp"

#include <stdexcept>

namespace telewalk::nlp {

namespace {

struct Entry {
  std::string_view name;
  std::unique_ptr<NlpSolver> (*factory)(const SolverSettings&);
};

// One line per backend.
constexpr Entry kRegistry[] = {
    {"sqp", &qp::makeFromSettings<NlpSolver, SqpSolver>},
    {"ipopt", &qp::makeFromSettings<NlpSolver, IpoptNlpSolver>},
    {"nlopt-slsqp", &qp::makeFromSettings<NlpSolver, NloptSlsqpNlpSolver>},
};

}  // namespace

std::unique_ptr<NlpSolver> makeNlpSolver(std::string_view name, const SolverSettings& settings) {
  for (const Entry& e : kRegistry)
    if (e.name == name) return e.factory(settings);
  std::string known;
  for (const std::string& n : registeredNlpSolvers()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown NLP solver \"" + std::string(name) + "\" (known: " + known + ")");
}

std::vector<std::string> registeredNlpSolvers() {
  std::vector<std::string> names;
  for (const Entry& e : kRegistry) names.emplace_back(e.name);
  return names;
}

}  // namespace telewalk::nlp
