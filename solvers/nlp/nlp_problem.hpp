#pragma once
/// @file nlp_problem.hpp
/// The nonlinear program every NLP backend solves, as callbacks the caller implements (our own
/// counterpart of Ipopt's TNLP), its validated structure, status, result and the project's residuals.
///
///   minimise    f(x)
///   subject to  g_lower <= g(x) <= g_upper    (row i is an equality where g_lower(i) == g_upper(i))
///               x_lower <=   x  <= x_upper
///
/// Infinity: +-inf, and any |bound| >= 1e20 (qp::kInfinity) counts as infinite too.
///
/// Multiplier sign convention (ONE for every backend, the same as the QP side):
///   Lagrangian     L(x, y_g, y_x) = f(x) + y_g' g(x) + y_x' x
///   stationarity   grad f(x) + J(x)' y_g + y_x = 0
///   y >= 0 where an upper bound is active, y <= 0 where a lower bound is active, 0 where inactive;
///   an equality row may have either sign. (Ipopt's lambda is y_g; y_x = z_U - z_L.)
///
/// Sparsity is declared once (structure calls), values are filled per call into preallocated arrays:
/// the Jacobian J = dg/dx as triplets (row, col), the Hessian of the Lagrangian
///   sigma * hess f(x) + sum_i y_g(i) hess g_i(x)
/// as lower-triangle triplets (row >= col). A problem without a Hessian says so
/// (HessianSource::None: the backend uses a quasi-Newton approximation), and a least-squares cost may
/// also give its residuals, f(x) = 1/2 ||r(x)||^2 exactly, with the residual Jacobian: the Gauss-Newton
/// approximation J_r' J_r of the cost Hessian (constraint curvature left out), which is what the MPC
/// wants (positive semidefinite, no multipliers).

#include "solvers/qp_problem.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::nlp {

using qp::isInfiniteBound;
using qp::kInfinity;

/// Which second-order information the problem gives.
enum class HessianSource {
  None,         ///< no Hessian: backends use quasi-Newton (BFGS / limited-memory)
  Exact,        ///< hessianStructure() and hessianValues() of the Lagrangian
};

/// Sizes, declared once per problem (they must not change between calls on one problem object).
struct NlpDimensions {
  int variables = 0;             ///< n
  int constraints = 0;           ///< m (rows of g)
  int jacobian_nonzeros = 0;     ///< triplets of dg/dx
  HessianSource hessian = HessianSource::None;
  int hessian_nonzeros = 0;      ///< lower-triangle triplets (Exact only)
  int residuals = 0;             ///< Gauss-Newton form: number of residuals r(x) (0 = none)
  int residual_jacobian_nonzeros = 0;  ///< triplets of dr/dx
};

/// The caller's problem. Structure and bounds calls are const; evaluation calls may cache (non-const).
/// Every evaluation returns false when it cannot evaluate at x (the backend then stops with
/// NumericalFailure); a returned NaN or Inf is treated the same. x has size n in every call.
class NlpProblem {
 public:
  virtual ~NlpProblem() = default;

  virtual NlpDimensions dimensions() const = 0;
  /// [out] x_lower, x_upper (n), g_lower, g_upper (m). May change between solves (e.g. the MPC's
  /// initial-state row), never the structure.
  virtual void bounds(Eigen::Ref<Eigen::VectorXd> x_lower, Eigen::Ref<Eigen::VectorXd> x_upper,
                      Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const = 0;
  /// [out] rows, cols (jacobian_nonzeros): entry k of jacobianValues() is dg_rows(k) / dx_cols(k).
  virtual void jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const = 0;
  /// Exact only: [out] lower-triangle rows >= cols (hessian_nonzeros).
  virtual void hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
    (void)rows;
    (void)cols;
  }
  /// Gauss-Newton only: [out] rows (residual index), cols (residual_jacobian_nonzeros).
  virtual void residualJacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
    (void)rows;
    (void)cols;
  }

  virtual bool cost(const Eigen::VectorXd& x, double& f) = 0;
  /// [out] gradient (n).
  virtual bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> gradient) = 0;
  /// [out] g (m).
  virtual bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) = 0;
  /// [out] values (jacobian_nonzeros), in the order of jacobianStructure().
  virtual bool jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) = 0;
  /// Exact only: [out] values (hessian_nonzeros) of sigma hess f + sum_i y_g(i) hess g_i.
  virtual bool hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y_g,
                             Eigen::Ref<Eigen::VectorXd> values) {
    (void)x;
    (void)sigma;
    (void)y_g;
    (void)values;
    return false;
  }
  /// Gauss-Newton only: [out] r (residuals), with cost(x) == 1/2 ||r||^2.
  virtual bool residuals(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> r) {
    (void)x;
    (void)r;
    return false;
  }
  /// Gauss-Newton only: [out] values (residual_jacobian_nonzeros).
  virtual bool residualJacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) {
    (void)x;
    (void)values;
    return false;
  }
};

/// The problem's declared structure and bounds, read and checked by readStructure(). Backends work
/// from this copy; re-reading at unchanged sizes allocates nothing.
struct NlpStructure {
  NlpDimensions dimensions;
  Eigen::VectorXd x_lower, x_upper, g_lower, g_upper;
  Eigen::VectorXi jacobian_rows, jacobian_cols;
  Eigen::VectorXi hessian_rows, hessian_cols;
  Eigen::VectorXi residual_rows, residual_cols;
  std::vector<std::int64_t> scratch_keys;  // the uniqueness check's sorted (row, col) keys

  int n() const { return dimensions.variables; }
  int m() const { return dimensions.constraints; }
  bool hasExactHessian() const { return dimensions.hessian == HessianSource::Exact; }
  bool hasGaussNewton() const { return dimensions.residuals > 0; }
};

/// Reads dimensions, bounds and the three sparsity patterns of `problem` into `s` and checks them.
/// Returns "" when well formed, else the first reason: a negative size; n == 0; a NaN bound; a lower
/// bound above its upper bound (names the index and both values); a triplet index out of range, a
/// Hessian triplet above the diagonal, or two triplets at the same (row, col) (names both entries).
std::string readStructure(const NlpProblem& problem, NlpStructure& s);

/// Outcome of a solve. Only `Solved` means x and the multipliers are usable.
enum class NlpStatus {
  Solved,             ///< the backend converged AND the project's residuals passed the tolerances
  MaxIterations,      ///< max_iterations reached; x is the last iterate
  TimeLimit,          ///< time_limit_s reached; x is the last iterate
  RealTimeIteration,  ///< by design: the configured k SQP steps were taken (residuals say how close)
  Infeasible,         ///< the backend found the constraints (locally) inconsistent
  NumericalFailure,   ///< backend or evaluation failed, or claimed success but the residual check failed
  InvalidInput,       ///< the problem, initial guess or settings failed validation (see message)
  NotSolved,          ///< solve() was not called yet
};

/// "solved", "max-iterations", "time-limit", "real-time-iteration", "infeasible",
/// "numerical-failure", "invalid-input", "not-solved".
std::string_view toString(NlpStatus status);

/// The project's own optimality measures (infinity norms), computed from the problem's callbacks at the
/// returned (x, y_g, y_x). NlpResult holds them absolute and relative (see computeNlpResiduals()).
struct NlpResiduals {
  double constraint_violation = std::numeric_limits<double>::infinity();  ///< max row violation of g
  double bound_violation = std::numeric_limits<double>::infinity();       ///< max violation of x bounds
  double stationarity = std::numeric_limits<double>::infinity();  ///< ||grad f + J'y_g + y_x||_inf, see below
  double complementarity = std::numeric_limits<double>::infinity();  ///< max |y_i| * slack_i, see below
};

/// Evaluates grad f, g and J at x through the callbacks (scratch in `work`) and computes
///   constraint_violation = max_i max(g_lower_i - g_i, g_i - g_upper_i, 0); relative: each divided by
///                          max(1, |violated bound|);
///   bound_violation      = the same for x and its bounds;
///   stationarity         = max(||grad f + J'y_g + y_x||_inf, largest |y| on the side of an infinite
///                          bound); relative: divided by max(1, ||grad f||, ||J'y_g||, ||y_x||);
///   complementarity      = max over rows and variables of |y| times the slack to the bound its sign
///                          points at (y > 0: upper - value, y < 0: value - lower; equalities 0);
///                          relative: divided by max(1, |f(x)|) (both are in the units of f).
/// Any NaN/Inf in x or the multipliers, or an evaluation that fails, makes every residual +inf.
/// Returns false when an evaluation failed. Does not allocate once `work` is sized.
struct NlpResidualWork {
  Eigen::VectorXd gradient, g, jacobian_values, jty;
};
bool computeNlpResiduals(NlpProblem& problem, const NlpStructure& s, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& y_g, const Eigen::VectorXd& y_x, NlpResidualWork& work,
                         NlpResiduals& absolute, NlpResiduals& relative, double& objective);

/// The same residuals from values the caller already evaluated at x (f, its gradient, g and the
/// Jacobian values); `jty` (size n) is scratch. Used by the SQP's convergence test on every iterate.
void residualsFromValues(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g,
                         const Eigen::VectorXd& y_x, double f, const Eigen::VectorXd& gradient,
                         const Eigen::VectorXd& g, const Eigen::VectorXd& jacobian_values, Eigen::VectorXd& jty,
                         NlpResiduals& absolute, NlpResiduals& relative);

/// True if the relative residuals pass: violations <= constraint_violation_tolerance, stationarity
/// and complementarity <= tolerance.
bool residualsPass(const NlpResiduals& relative, double tolerance, double constraint_violation_tolerance);

/// The lower triangle of the Gauss-Newton matrix J_r' J_r as triplets, from the residual Jacobian's
/// pattern: build() once per structure (allocates), values() per evaluation (does not).
class GaussNewtonHessian {
 public:
  void build(const NlpStructure& s) { build(s.n(), s.dimensions.residuals, s.residual_rows, s.residual_cols); }
  /// The same for any triplet matrix with `num_rows` rows over n columns; rows whose `row_mask` entry is
  /// 0 are left out (nullptr: all rows).
  void build(int n, int num_rows, const Eigen::VectorXi& rows, const Eigen::VectorXi& cols,
             const std::vector<unsigned char>* row_mask = nullptr);
  int nonzeros() const { return static_cast<int>(rows_.size()); }
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<int>& cols() const { return cols_; }
  /// [out] values(k) = scale * (J_r' W J_r)(rows()[k], cols()[k]) from the residual Jacobian values,
  /// W = diag(row_weights) (nullptr: identity).
  void values(const Eigen::VectorXd& residual_jacobian_values, double scale, Eigen::Ref<Eigen::VectorXd> out,
              const Eigen::VectorXd* row_weights = nullptr) const;

 private:
  std::vector<int> rows_, cols_;
  std::vector<int> first_, second_, target_, row_;  // out[target] += w[row] v[first] v[second]
};

/// The one result object of every NLP backend. Counters start at -1; message starts "solve was not called".
struct NlpResult {
  NlpStatus status = NlpStatus::NotSolved;
  Eigen::VectorXd x;    ///< n: solution (last iterate if not Solved)
  Eigen::VectorXd y_g;  ///< m: constraint multipliers (sign convention in the file comment)
  Eigen::VectorXd y_x;  ///< n: bound multipliers
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< f(x)
  int iterations = -1;       ///< backend iterations (SQP steps, Ipopt iterations, NLopt evaluations)
  int qp_iterations = -1;    ///< SQP only: sum of the QP backend's iterations
  double solve_time_s = -1.0;  ///< wall time of solve(), seconds
  NlpResiduals residuals;           ///< the project's, absolute
  NlpResiduals relative_residuals;  ///< the same, scaled (what acceptance uses)
  std::string message = "solve was not called";

  bool isSolutionUsable() const { return status == NlpStatus::Solved; }
};

}  // namespace telewalk::nlp
