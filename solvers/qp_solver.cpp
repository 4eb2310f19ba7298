#include "solvers/qp_solver.hpp"

#include <chrono>
#include <cstdio>

namespace telewalk::qp {

void CommonOptions::read(SettingsReader& reader, int min_iterations) {
  const double inf = std::numeric_limits<double>::infinity();
  reader.read("max_iterations", max_iterations, min_iterations, 100'000'000);
  reader.read("time_limit_s", time_limit_s, 1e-9, inf);
  reader.read("primal_tolerance", primal_tolerance, 1e-15, 1.0);
  reader.read("dual_tolerance", dual_tolerance, 1e-15, 1.0);
  reader.read("gap_tolerance", gap_tolerance, 1e-15, 1.0);
}

const QpResult& QpSolver::solve(const QpProblem& problem, const QpDataChange& change) {
  const auto start = std::chrono::steady_clock::now();
  QpResult& r = result_;
  r.has_certificate = false;
  r.summary = QpSolveSummary{};
  // H and A the caller vouches for (bit-identical to the previous solve's, which passed) are not
  // checked again; everything else is, on every solve.
  const bool same_size = problem.numVariables() == valid_n_ && problem.numConstraints() == valid_m_;
  const bool skip_h = same_size && change.hessian == DataChange::Unchanged;
  const bool skip_a = same_size && change.constraint_matrix == DataChange::Unchanged;
  std::string reason = problem.validate(!skip_h, !skip_a);
  valid_n_ = valid_m_ = -1;
  if (!reason.empty()) {
    r.status = QpStatus::InvalidInput;
    r.message = "invalid input: " + reason;
    r.iterations = 0;
    r.objective = std::numeric_limits<double>::quiet_NaN();
    r.residuals = r.relative_residuals = QpResiduals{};
    r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
  const Eigen::Index n = problem.numVariables();
  const Eigen::Index m = problem.numConstraints();
  if (r.x.size() != n) r.x.setZero(n);
  if (r.y_A.size() != m) r.y_A.setZero(m);
  if (r.y_bounds.size() != n) r.y_bounds.setZero(n);
  valid_n_ = n;
  valid_m_ = m;
  if (residual_ax_.size() != m) residual_ax_.setZero(m);
  if (residual_aty_.size() != n) residual_aty_.setZero(n);
  if (r.message.capacity() < 256) r.message.reserve(256);
  r.iterations = 0;
  solveImpl(problem, change, r);
  const CommonOptions& o = common();
  if (r.status == QpStatus::Infeasible && r.has_certificate) {
    // The backend's certificate, checked from the problem data (the residuals below do not apply).
    double residual = 0.0, support = 0.0;
    if (!verifyInfeasibilityCertificate(problem, r.y_A, r.y_bounds, o.primal_tolerance, &residual, &support)) {
      char buffer[320];
      std::snprintf(buffer, sizeof(buffer),
                    "%.*s reported infeasible but its certificate does not verify: |A'y + y_b| %.3g, "
                    "support %.3g (must be < 0)",
                    static_cast<int>(name().size()), name().data(), residual, support);
      r.status = QpStatus::NumericalFailure;
      r.message = buffer;
    }
  }
  computeResiduals(problem, r.x, r.y_A, r.y_bounds, r.residuals, r.relative_residuals, r.objective, &residual_ax_,
                   &residual_aty_);
  if (r.status == QpStatus::Solved) {
    const QpResiduals& rel = r.relative_residuals;
    if (!(rel.primal <= o.primal_tolerance && rel.dual <= o.dual_tolerance && rel.gap <= o.gap_tolerance)) {
      char buffer[320];
      std::snprintf(buffer, sizeof(buffer),
                    "%.*s reported solved but the residual check failed: relative primal %.3g (tol %.3g), "
                    "dual %.3g (tol %.3g), gap %.3g (tol %.3g)",
                    static_cast<int>(name().size()), name().data(), rel.primal, o.primal_tolerance,
                    rel.dual, o.dual_tolerance, rel.gap, o.gap_tolerance);
      r.status = QpStatus::NumericalFailure;
      r.message = buffer;
    }
  }
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace telewalk::qp
