#pragma once
/// @file ceres_solver.hpp
/// Ceres as an (APPROXIMATE) QP backend, by turning the QP into nonlinear least squares:
///   H + eps I = L L' (Cholesky; eps = hessian_regularization * max(1, max H_ii), so that a
///   semidefinite H works), so 1/2 x'Hx + g'x = 1/2 ||L'x + L^-1 g||^2 + const (up to eps);
///   every equality row a'x = b becomes a residual sqrt(w) (a'x - b), every finite side of an
///   inequality row a hinge sqrt(w) max(0, lbA - a'x) / sqrt(w) max(0, a'x - ubA), with
///   w = constraint_weight; variable bounds are Ceres parameter bounds (exact).
/// This is a penalty method: rows are violated by about |y| / w, so the result is approximate and its
/// residuals are reported honestly (the status is often NumericalFailure at tight tolerances, not
/// Solved). Multipliers are estimated from the final x with estimateMultipliers().
/// Infeasibility and unboundedness are not detected. Warm start: previous x as the initial point.

#include "solvers/qp_solver.hpp"

#include <optional>

namespace telewalk::qp {

class CeresQpSolver final : public QpSolver {
 public:
  struct Options {
    int max_iterations = 200;        ///< Ceres max_num_iterations
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< max_solver_time_in_seconds
    double primal_tolerance = 1e-6;  ///< acceptance (see CommonOptions)
    double dual_tolerance = 1e-6;
    double gap_tolerance = 1e-6;
    double constraint_weight = 1e10; ///< w: squared weight of each constraint residual
    double hessian_regularization = 1e-12;  ///< eps relative to max(1, max H_ii)
    double function_tolerance = 1e-16;
    double gradient_tolerance = 1e-16;
    double parameter_tolerance = 1e-14;
    double active_tolerance = 1e-6;  ///< constraint counted active for the multiplier estimate
    bool warm_start = true;

    /// Keys: the five common ones and the fields above by name.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  CeresQpSolver();
  explicit CeresQpSolver(const Options& options);
  ~CeresQpSolver() override;

  std::string_view name() const override { return "ceres"; }
  std::string libraryVersion() const override;
  void reserve(Eigen::Index n, Eigen::Index m) override;
  void resetWarmStart() override { have_x_ = false; }
  bool supportsWarmStart() const override { return options_.warm_start; }

 protected:
  void solveImpl(const QpProblem& problem, QpResult& result) override;
  const CommonOptions& common() const override { return common_; }

 private:
  Options options_;
  CommonOptions common_;
  Eigen::VectorXd x_prev_;
  bool have_x_ = false;
};

}  // namespace telewalk::qp
