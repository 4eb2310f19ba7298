#pragma once
/// @file active_set_solver.hpp
/// The in-house dense dual active-set QP solver (the one the robot deploys).
///
/// Method: Goldfarb-Idnani dual active set (as quadprog / eiquadprog / qpmad) with
///  - H = L L' (Cholesky) once per distinct H, J = L^-T Q and the upper-triangular R with
///    Q' L^-1 N = [R; 0] for the active normals N; a constraint is added with one Householder
///    reflection on the free columns of J, dropped with Givens rotations;
///  - bounds as simple constraints (their normal e_j is never formed: J' e_j is a row of J);
///  - two-sided rows lbA <= a'x <= ubA as two one-sided constraints; equalities (lbA == ubA,
///    lb == ub) are added first and never dropped;
///  - linearly dependent constraints detected by ||Q2' L^-1 n|| <= linear_dependence_tolerance *
///    ||L^-1 n||: a dependent equality is skipped if consistent, else the problem is Infeasible;
///    a dependent inequality takes a pure dual step (the GI rule), so duplicated rows are handled;
///    zero rows are ignored when 0 satisfies their bounds, else Infeasible;
///  - infeasibility reported only from the GI certificate (no primal step and no dual step
///    possible) or an inconsistent dependent equality: never a wrong Solved;
///  - warm start (hot start): the solver keeps the factorization of the last active set. If H and
///    the rows of the active constraints are bit-identical to the last solve, the factorization is
///    reused as is (only changed/invalid constraints are dropped); if only H changed, equalities
///    and the previous active inequalities are re-added to a fresh factorization. Then x and the
///    multipliers are computed directly on that working set, inequalities with a negative
///    multiplier are dropped (most negative first), and the GI iterations continue from there;
///  - positive SEMIdefinite H: when the Cholesky of H fails or a pivot^2 <= pd_tolerance *
///    max(1, max H_ii), a proximal outer loop solves min 1/2x'Hx + g'x + rho/2 ||x - x_k||^2
///    (rho = proximal_rho * max(1, max H_ii)) repeatedly, warm-started, until rho ||x_k+1 - x_k||
///    is below the dual tolerance; a step direction d with H d = 0, g'd < 0 and d in the recession
///    cone of the constraints is reported as DualInfeasible (unbounded). H that is indefinite
///    (Cholesky of H + rho I fails) gives InvalidInput;
///  - iteration cap (max_iterations counts added + dropped constraints) as the cycling guard;
///  - at the end x and the multipliers are recomputed from the final factorization (one refinement).
/// No heap allocation inside solve() after reserve() or the first solve at a size (tested).

#include "solvers/qp_solver.hpp"

#include <optional>
#include <vector>

namespace telewalk::qp {

class ActiveSetSolver final : public QpSolver {
 public:
  struct Options {
    int max_iterations = 1000;   ///< added + dropped constraints per solve (all proximal rounds)
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< wall time per solve
    double primal_tolerance = 1e-9;  ///< acceptance of the result (see CommonOptions)
    double dual_tolerance = 1e-9;
    double gap_tolerance = 1e-9;
    /// A constraint is violated when its slack < -feasibility_tolerance * max(1, |bound|).
    double feasibility_tolerance = 1e-12;
    /// Relative test for a new normal depending on the active ones (see file comment).
    double linear_dependence_tolerance = 1e-10;
    /// H is treated as only semidefinite when a Cholesky pivot^2 <= pd_tolerance * max(1, max H_ii).
    double pd_tolerance = 1e-12;
    /// Proximal weight for semidefinite H, relative to max(1, max H_ii).
    double proximal_rho = 1e-6;
    /// Outer proximal iterations at most (semidefinite H only).
    int max_proximal_iterations = 2000;
    /// Use the previous solve's active set and factorization.
    bool warm_start = true;

    /// Reads keys max_iterations, time_limit_s, primal_tolerance, dual_tolerance, gap_tolerance,
    /// feasibility_tolerance, linear_dependence_tolerance, pd_tolerance, proximal_rho,
    /// max_proximal_iterations, warm_start. Unknown keys, wrong types and out-of-range values give
    /// std::nullopt and a message in *error naming key, value and bound.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
    /// True if every field is in range, else false with the reason in *error.
    bool isValid(std::string* error) const;
  };

  /// @throws std::invalid_argument if !options.isValid().
  ActiveSetSolver();
  explicit ActiveSetSolver(const Options& options);
  ~ActiveSetSolver() override;

  std::string_view name() const override { return "active-set"; }
  void reserve(Eigen::Index n, Eigen::Index m) override;
  void resetWarmStart() override;
  bool supportsWarmStart() const override { return options_.warm_start; }

  const Options& options() const { return options_; }
  /// Number of constraints in the working set at the end of the last solve (equalities included).
  int activeSetSize() const { return q_; }
  /// True if the last solve used the proximal loop (H only semidefinite).
  bool usedProximal() const { return prox_mode_; }

 protected:
  void solveImpl(const QpProblem& problem, QpResult& result) override;
  const CommonOptions& common() const override { return common_; }

 private:
  // Constraint ids: [0, 2m) rows (id = 2 i + side), [2m, 2m + 2n) bounds; side 0 = lower
  // (normal +a, rhs lb), side 1 = upper (normal -a, rhs -ub).
  bool factorHessian(const QpProblem& p);
  void prepareRows(const QpProblem& p);
  double rhs(const QpProblem& p, int id) const;
  double normalDotX(int id) const;  // uses Ax_ / x_
  void computeD(int id);            // d_ = J' n_id
  bool dependentD() const;          // uses d_, q_
  void addConstraint(int id, bool equality, double multiplier);  // uses d_
  void dropConstraint(int k);
  void computeStep();               // z_ = J2 d2, r_ = R^-1 d1
  void computeSubspacePoint(const QpProblem& p);  // x_, u_ from the working set and g_eff_
  bool isValidInequality(const QpProblem& p, int id) const;
  QpStatus runDual(const QpProblem& p, int& iterations, double deadline_s);
  void updateAx(const QpProblem& p);
  double elapsed() const;

  Options options_;
  CommonOptions common_;
  Eigen::Index n_ = -1, m_ = -1;

  Eigen::MatrixXd H_cache_, L_, Jinv_, J_, R_, Jeq_, Req_, AT_;
  Eigen::VectorXd x_, u_, d_, z_, r_, w_, v_, b_act_, g_eff_, Ax_, rownorm_, x_prox_, dx_;
  std::vector<int> active_, skipped_, eq_ids_, new_eq_ids_, dep_eq_ids_, prev_ids_, eq_snapshot_ids_;
  std::vector<unsigned char> is_eq_, row_changed_, zero_row_, in_active_;
  int q_ = 0, q_eq_ = 0;
  bool factor_valid_ = false, prox_mode_ = false, snapshot_valid_ = false, state_valid_ = false;
  bool have_prev_x_ = false;
  double rho_ = 0.0;
  double start_time_ = 0.0;
};

}  // namespace telewalk::qp
