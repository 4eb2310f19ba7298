#include "solvers/qp_solver.hpp"

#include <chrono>
#include <cstdio>

namespace telewalk::qp {

void CommonOptions::read(SettingsReader& reader) {
  const double inf = std::numeric_limits<double>::infinity();
  reader.read("max_iterations", max_iterations, 1, 100'000'000);
  reader.read("time_limit_s", time_limit_s, 1e-9, inf);
  reader.read("primal_tolerance", primal_tolerance, 1e-15, 1.0);
  reader.read("dual_tolerance", dual_tolerance, 1e-15, 1.0);
  reader.read("gap_tolerance", gap_tolerance, 1e-15, 1.0);
}

const QpResult& QpSolver::solve(const QpProblem& problem) {
  const auto start = std::chrono::steady_clock::now();
  QpResult& r = result_;
  std::string reason = problem.validate();
  if (!reason.empty()) {
    r.status = QpStatus::InvalidInput;
    r.message = "invalid input: " + reason;
    r.iterations = 0;
    r.objective = std::numeric_limits<double>::quiet_NaN();
    r.residuals = QpResiduals{};
    r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
  const Eigen::Index n = problem.numVariables();
  const Eigen::Index m = problem.numConstraints();
  if (r.x.size() != n) r.x.setZero(n);
  if (r.y_A.size() != m) r.y_A.setZero(m);
  if (r.y_bounds.size() != n) r.y_bounds.setZero(n);
  if (r.message.capacity() < 256) r.message.reserve(256);
  r.iterations = 0;
  solveImpl(problem, r);
  QpResiduals s;
  computeResidualsAndScales(problem, r.x, r.y_A, r.y_bounds, r.residuals, s, r.objective);
  if (r.status == QpStatus::Solved) {
    const CommonOptions& o = common();
    const double tp = o.primal_tolerance * std::max(1.0, s.primal);
    const double td = o.dual_tolerance * std::max(1.0, s.dual);
    const double tg = o.gap_tolerance * std::max(1.0, s.gap);
    if (!(r.residuals.primal <= tp && r.residuals.dual <= td && r.residuals.gap <= tg)) {
      char buffer[320];
      std::snprintf(buffer, sizeof(buffer),
                    "%.*s reported solved but the residual check failed: primal %.3g (tol %.3g), "
                    "dual %.3g (tol %.3g), gap %.3g (tol %.3g)",
                    static_cast<int>(name().size()), name().data(), r.residuals.primal, tp,
                    r.residuals.dual, td, r.residuals.gap, tg);
      r.status = QpStatus::NumericalFailure;
      r.message = buffer;
    }
  }
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace telewalk::qp
