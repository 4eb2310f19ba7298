#pragma once
/// @file qp_problem.hpp
/// The dense QP every backend solves, its status enum, its result, and the project's own residuals.
///
///   minimise    1/2 x'Hx + g'x
///   subject to  lbA <= A x <= ubA     (row i is an equality where lbA(i) == ubA(i))
///               lb  <=   x <= ub
///
/// Infinity is +-std::numeric_limits<double>::infinity(); any |value| >= 1e20 (kInfinity) in a bound
/// is treated as infinite too (the Maros-Meszaros convention).
///
/// Multiplier sign convention (ONE for every backend):
///   stationarity   H x + g + A' y_A + y_bounds = 0
///   y >= 0 where an upper bound (ubA or ub) is active, y <= 0 where a lower bound is active,
///   y == 0 where the constraint is inactive; an equality row may have either sign.

#include <Eigen/Dense>

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace telewalk::qp {

/// Any bound with |value| >= kInfinity is treated as infinite.
inline constexpr double kInfinity = 1e20;

/// True if `bound` means "no bound" (|bound| >= 1e20 or +-inf).
inline bool isInfiniteBound(double bound) { return !(bound > -kInfinity && bound < kInfinity); }

/// Dense QP data. Sizes: H n x n (symmetric), g n, A m x n, lbA/ubA m, lb/ub n.
/// `resize(n, m)` allocates once; afterwards overwrite the numbers in place between solves.
struct QpProblem {
  Eigen::MatrixXd H;    ///< n x n, symmetric (positive semidefinite for a convex QP)
  Eigen::VectorXd g;    ///< n
  Eigen::MatrixXd A;    ///< m x n general constraint rows
  Eigen::VectorXd lbA;  ///< m, -inf for none
  Eigen::VectorXd ubA;  ///< m, +inf for none
  Eigen::VectorXd lb;   ///< n, -inf for none
  Eigen::VectorXd ub;   ///< n, +inf for none

  QpProblem() = default;
  QpProblem(Eigen::Index n, Eigen::Index m) { resize(n, m); }

  /// Allocates every field for n variables and m rows: H = 0, g = 0, A = 0, all bounds infinite.
  void resize(Eigen::Index n, Eigen::Index m);

  Eigen::Index numVariables() const { return g.size(); }
  Eigen::Index numConstraints() const { return A.rows(); }

  /// Empty string if the problem is well formed, else the first reason found: size mismatch, NaN or
  /// Inf in H, g or A, NaN in a bound, lb > ub, lbA > ubA, or H not symmetric (|H-H'| > 1e-9*(1+|H|)).
  /// Does not allocate when the problem is valid.
  std::string validate() const;

  /// 1/2 x'Hx + g'x (without any constant). @pre x.size() == n.
  double objective(const Eigen::Ref<const Eigen::VectorXd>& x) const;
};

/// Outcome of a solve. Only `Solved` means x and the multipliers are usable.
enum class QpStatus {
  Solved,            ///< the backend converged AND the project's residuals passed the tolerances
  Infeasible,        ///< the constraints admit no point (certified by the backend)
  DualInfeasible,    ///< the objective is unbounded below on the feasible set
  IterationLimit,    ///< max_iterations reached; x is the last iterate
  TimeLimit,         ///< time_limit_s reached; x is the last iterate
  NumericalFailure,  ///< backend failed, or claimed success but the residual check failed
  InvalidInput,      ///< the problem failed validation (see message); x is not touched
  NotSolved,         ///< solve() was not called yet
};

/// "solved", "infeasible", "dual-infeasible", "iteration-limit", "time-limit",
/// "numerical-failure", "invalid-input", "not-solved".
std::string_view toString(QpStatus status);

/// The project's own optimality measures (absolute, infinity norms).
struct QpResiduals {
  double primal = std::numeric_limits<double>::infinity();  ///< largest bound/row violation
  double dual = std::numeric_limits<double>::infinity();    ///< ||Hx + g + A'y_A + y_bounds||_inf
  double gap = std::numeric_limits<double>::infinity();     ///< |primal - dual objective|, see below
};

/// Computes the residuals of (x, y_A, y_bounds) for `problem`:
///   primal = max over rows and variables of max(lb - v, v - ub, 0) (infinite bounds ignored)
///   dual   = ||H x + g + A' y_A + y_bounds||_inf
///   gap    = |x'Hx + g'x + sum_i (ubA_i max(y_i,0) + lbA_i min(y_i,0)) + (same for lb, ub)|,
///            where an infinite bound times a zero multiplier counts 0 and an infinite bound times a
///            nonzero multiplier makes gap = +inf (the multiplier is dual infeasible).
/// @pre sizes match the problem (x n, y_A m, y_bounds n).
QpResiduals computeResiduals(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& y_A,
                             const Eigen::Ref<const Eigen::VectorXd>& y_bounds);

/// Scales used to make the residual tolerances relative: each residual is accepted when it is
/// <= tolerance * max(1, scale). primal: largest |finite bound| and |A x|_inf, |x|_inf;
/// dual: largest of |Hx|, |g|, |A'y_A|, |y_bounds| (inf norms); gap: largest of |x'Hx|, |g'x|, and the
/// bound-multiplier sum.
QpResiduals computeResidualScales(const QpProblem& problem,
                                  const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& y_A,
                                  const Eigen::Ref<const Eigen::VectorXd>& y_bounds);

/// One pass computing computeResiduals(), computeResidualScales() and the objective 1/2x'Hx + g'x
/// (what QpSolver::solve() uses). [out] residuals, scales, objective. Does not allocate.
void computeResidualsAndScales(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& y_A,
                               const Eigen::Ref<const Eigen::VectorXd>& y_bounds, QpResiduals& residuals,
                               QpResiduals& scales, double& objective);

/// The one result object of every backend. Counters start at -1; message starts "solve was not called".
struct QpResult {
  QpStatus status = QpStatus::NotSolved;
  Eigen::VectorXd x;         ///< n primal solution (last iterate if not Solved)
  Eigen::VectorXd y_A;       ///< m row multipliers (sign convention in the file comment)
  Eigen::VectorXd y_bounds;  ///< n bound multipliers
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< 1/2 x'Hx + g'x
  int iterations = -1;        ///< backend iterations (active-set: added + dropped constraints)
  double solve_time_s = -1.0; ///< wall time of solve(), seconds
  QpResiduals residuals;      ///< computed by computeResiduals(), never by the backend
  std::string message = "solve was not called";

  bool isSolutionUsable() const { return status == QpStatus::Solved; }
};

}  // namespace telewalk::qp
