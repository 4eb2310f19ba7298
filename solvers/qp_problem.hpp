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
  std::string validate() const { return validate(true, true); }
  /// The same, with the checks of H (finite, symmetric) and of A (finite) optional: a caller that
  /// knows H or A is bit-identical to data that already passed (QpSolver::solve() with a
  /// DataChange::Unchanged hint after a valid solve) skips them. Sizes and bounds are always checked.
  std::string validate(bool check_hessian, bool check_constraint_matrix) const;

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

/// The project's own optimality measures (infinity norms). QpResult holds them twice: absolute
/// (`residuals`) and relative (`relative_residuals`, each divided by its own scale, see
/// computeResiduals()); a backend's "solved" is accepted on the relative ones.
struct QpResiduals {
  double primal = std::numeric_limits<double>::infinity();  ///< largest bound/row violation
  double dual = std::numeric_limits<double>::infinity();    ///< ||Hx + g + A'y_A + y_bounds||_inf
  double gap = std::numeric_limits<double>::infinity();     ///< |primal - dual objective|, see below
};

/// Computes the residuals of (x, y_A, y_bounds) for `problem`, absolute and relative:
///   primal = max over rows and variables of max(lb - v, v - ub, 0) (infinite bounds ignored);
///            relative: each violation divided by max(1, |violated bound|, sum_j |a_ij x_j|) of its
///            own row (a bound: max(1, |bound|)), so that one large bound elsewhere scales nothing;
///   dual   = max(||H x + g + A' y_A + y_bounds||_inf, largest |y| on the side of an infinite bound
///            (such a multiplier is dual infeasible)); relative: divided by
///            max(1, ||Hx||, ||g||, ||A'y_A||, ||y_bounds||);
///   gap    = |x'Hx + g'x + sum_i (ubA_i max(y_i,0) + lbA_i min(y_i,0)) + (same for lb, ub)|, with
///            the multipliers on the side of an infinite bound left out (they are in `dual`); relative:
///            divided by max(1, |x'Hx|, |g'x|, sum of |bound * multiplier|).
/// A NaN or Inf anywhere in x, y_A or y_bounds makes every residual +inf. Also gives the objective
/// 1/2 x'Hx + g'x. Does not allocate. @pre sizes match the problem (x n, y_A m, y_bounds n).
/// `ax` (size m) and `aty` (size n), optional, are scratch: with them A x is one column-major sweep
/// and A'y_A is summed over the rows with y_i != 0 only (the inactive rows, most of them, cost
/// nothing); without them each row and column is a strided dot product. |A| |x| (the roundoff scale
/// of a row) is computed only for the rows that are violated.
void computeResiduals(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& y_A,
                      const Eigen::Ref<const Eigen::VectorXd>& y_bounds, QpResiduals& absolute,
                      QpResiduals& relative, double& objective, Eigen::VectorXd* ax = nullptr,
                      Eigen::VectorXd* aty = nullptr);

/// The absolute residuals only (see above).
QpResiduals computeResiduals(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& y_A,
                             const Eigen::Ref<const Eigen::VectorXd>& y_bounds);

/// Checks a Farkas certificate of primal infeasibility (y_A, y_bounds), sign convention as the
/// multipliers: A'y_A + y_bounds = 0 and the support value sum_i (ubA_i max(y_i,0) + lbA_i min(y_i,0))
/// + (same for the bounds) < 0 prove that no x satisfies the constraints. Accepted when, with y
/// scaled to ||y||_inf = 1, ||A'y_A + y_bounds||_inf <= tolerance * max(1, max_j sum_i |a_ij y_i|)
/// and support <= -tolerance * max(1, sum of |bound * y|). [out] *residual, *support (scaled y).
bool verifyInfeasibilityCertificate(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y_A,
                                    const Eigen::Ref<const Eigen::VectorXd>& y_bounds, double tolerance,
                                    double* residual, double* support);

/// How a solve went, beyond the status: filled by the backends that know (active-set fills all).
struct QpSolveSummary {
  std::string_view warm_start = "none";  ///< "cold", "active-set", "equalities", "factorization"
  int constraints_added = 0;             ///< inequalities that entered the working set
  int constraints_dropped = 0;           ///< inequalities that left it
  int active_constraints = 0;            ///< working-set size at the end (equalities included)
  int proximal_rounds = 0;               ///< outer proximal iterations (semidefinite H)
  std::string_view stop_reason = "";     ///< why the backend stopped, e.g. "no violated constraint"
};

/// The one result object of every backend. Counters start at -1; message starts "solve was not called".
struct QpResult {
  QpStatus status = QpStatus::NotSolved;
  Eigen::VectorXd x;         ///< n primal solution (last iterate if not Solved)
  Eigen::VectorXd y_A;       ///< m row multipliers (sign convention in the file comment)
  Eigen::VectorXd y_bounds;  ///< n bound multipliers
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< 1/2 x'Hx + g'x
  int iterations = -1;        ///< backend iterations (active-set: added + dropped constraints)
  double solve_time_s = -1.0; ///< wall time of solve(), seconds
  QpResiduals residuals;      ///< computed by computeResiduals(), never by the backend (absolute)
  QpResiduals relative_residuals;  ///< the same, each divided by its scale (what acceptance uses)
  /// Infeasible only: true if (y_A, y_bounds) hold a Farkas certificate (QpSolver::solve() checks it).
  bool has_certificate = false;
  QpSolveSummary summary;
  std::string message = "solve was not called";

  bool isSolutionUsable() const { return status == QpStatus::Solved; }
};

}  // namespace telewalk::qp
