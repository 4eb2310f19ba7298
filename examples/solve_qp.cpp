// Example 1: one QP, every backend, through the interface. The residuals printed are computed by
// telewalk from the data, not taken from the backend.
#include <cstdio>
#include <telewalk/solvers/qp_problem.hpp>
#include <telewalk/solvers/registry.hpp>

int main() {
  using namespace telewalk::qp;
  // minimise (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 <= 2,  0 <= x <= 1.5   -> x = (0.5, 1.5)
  QpProblem p(2, 1);
  p.H << 2, 0, 0, 2;
  p.g << -2, -4;
  p.A << 1, 1;
  p.ubA << 2;
  p.lb << 0, 0;
  p.ub << 1.5, 1.5;
  int wrong = 0;
  for (const std::string& name : registeredSolvers()) {
    auto solver = makeSolver(name);
    const QpResult& r = solver->solve(p);
    const bool ok = r.status == QpStatus::Solved && std::abs(r.x[0] - 0.5) < 1e-4 && std::abs(r.x[1] - 1.5) < 1e-4;
    std::printf("%-12s %-10s x = (%.6f, %.6f)  primal %.1e  dual %.1e  gap %.1e  (%s)\n", name.c_str(),
                std::string(toString(r.status)).c_str(), r.x[0], r.x[1], r.residuals.primal, r.residuals.dual,
                r.residuals.gap, solver->libraryVersion().c_str());
    wrong += ok ? 0 : 1;
  }
  return wrong == 0 ? 0 : 1;
}
