#pragma once
/// @file nlopt_solver.hpp
/// NLopt SLSQP (sequential least squares QP, gradient based) as a QP backend, with analytic
/// gradients: objective Hx + g, rows as vector equality / inequality constraints (each finite side
/// of a row is one inequality c(x) <= 0), variable bounds as NLopt bounds. NLopt returns no
/// multipliers, so they are estimated from the final x with estimateMultipliers() (least squares on
/// the constraints active at x) and the residuals are computed from those. NLopt cannot certify
/// infeasibility or unboundedness: such problems end as NumericalFailure / IterationLimit.
/// Warm start: the previous x is the starting point (when sizes are unchanged).

#include "solvers/qp_solver.hpp"

#include <optional>

namespace telewalk::qp {

/// "NLopt <major>.<minor>.<bugfix>" of the library linked (shared with the NLP backend).
std::string nloptLibraryVersion();

class NloptSlsqpSolver final : public QpSolver {
 public:
  struct Options {
    int max_iterations = 2000;       ///< NLopt maxeval (function evaluations)
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< NLopt maxtime if finite
    double primal_tolerance = 1e-6;  ///< acceptance (see CommonOptions)
    double dual_tolerance = 1e-6;
    double gap_tolerance = 1e-6;
    double ftol_rel = 1e-14;         ///< NLopt ftol_rel
    double xtol_rel = 1e-12;         ///< NLopt xtol_rel
    double constraint_tolerance = 1e-10;  ///< NLopt per-constraint tolerance
    double active_tolerance = 1e-7;  ///< constraint counted active for the multiplier estimate
    bool warm_start = true;          ///< start from the previous x

    /// Keys: the five common ones, ftol_rel, xtol_rel, constraint_tolerance, active_tolerance, warm_start.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  NloptSlsqpSolver();
  explicit NloptSlsqpSolver(const Options& options);
  ~NloptSlsqpSolver() override;

  std::string_view name() const override { return "nlopt-slsqp"; }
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
