#pragma once
/// @file active_set_solver.hpp
/// The in-house dense dual active-set QP solver (the one the robot deploys).
///
/// Method: Goldfarb-Idnani dual active set (as quadprog / eiquadprog / qpmad).
///  - H = L L' (Cholesky). The method works on J = L^-T Q and the upper-triangular R with
///    Q' L^-1 N = [R; 0] for the working-set normals N. A constraint enters with one Householder
///    reflection on the free columns of J, leaves with Givens rotations.
///  - Equalities (lbA == ubA, lb == ub) enter first and never leave. They are factorized compactly:
///    the Householder QR of L^-1 A_eq' (n x q_eq) is enough to get the equality-constrained minimizer
///    and its multipliers, so J is formed (L^-T by a direct triangular inversion, then the q_eq
///    reflections) only when an inequality has to enter. The whole-body QP, whose inequalities are
///    mostly inactive, then costs one Cholesky, one small QR and a few triangular solves.
///  - Bounds are simple constraints (their normal e_j is never formed: J' e_j is a row of J);
///    two-sided rows are two one-sided constraints.
///  - A normal that depends on the working set (||Q2' L^-1 n|| <= linear_dependence_tolerance *
///    ||L^-1 n||): a dependent equality is skipped and checked at the final x (consistent within
///    primal_tolerance * max(1, |b|, |a| |x|), else Infeasible); a dependent inequality takes a pure
///    dual step (the GI rule), so duplicated rows are handled. Zero rows are ignored when 0 satisfies
///    their bounds, else Infeasible.
///  - Infeasible always comes with a Farkas certificate in (y_A, y_bounds): A'y + y_bounds = 0 with a
///    negative support value. QpSolver::solve() verifies it from the problem data; a certificate that
///    does not verify turns the status into NumericalFailure.
///  - Positive SEMIdefinite H: when the Cholesky of H fails (or a pivot^2 <= pd_tolerance * max H_ii),
///    the extreme eigenvalues decide: lambda_min >= -psd_tolerance * max|lambda| is semidefinite up
///    to roundoff, anything below is refused as indefinite. A proximal outer loop then solves
///    min 1/2 x'Hx + g'x + rho/2 ||x - x_k||^2 repeatedly, warm-started, until rho ||x_k+1 - x_k|| is
///    below the dual tolerance; a direction d with H d = 0, g'd < 0 in the recession cone of the
///    constraints is reported as DualInfeasible (unbounded).
///  - Iteration cap (added + dropped constraints): max_iterations, or when it is 0 (the default)
///    1000 + 10 (n + m), so that it grows with the problem.
///  - Warm start: one state, `level_`, says what is still valid from the previous solve (nothing, the
///    Hessian factorization, the equality factorization, or the whole working set with J and R).
///    Each solve reuses the highest level its data allows (bit-identical H; the same equality rows),
///    and re-adds the previous active inequalities when only the factorization had to be redone.
///    Callers that know what changed say so with QpDataChange and skip the comparisons.
///  - Problems whose dense workspace would exceed memory_limit_mb are refused before allocating.
/// No heap allocation inside solve() after reserve() or the first solve at a size (tested).

#include "solvers/qp_solver.hpp"

#include <memory>
#include <optional>
#include <vector>

namespace telewalk::qp {

class ActiveSetSolver final : public QpSolver {
 public:
  struct Options {
    int max_iterations = 0;   ///< added + dropped constraints per solve; 0 = 1000 + 10 (n + m)
    double time_limit_s = std::numeric_limits<double>::infinity();  ///< wall time per solve
    double primal_tolerance = 1e-9;  ///< acceptance of the result (see CommonOptions)
    double dual_tolerance = 1e-9;
    double gap_tolerance = 1e-9;
    /// A constraint is violated when its slack < -feasibility_tolerance * max(1, |bound|).
    double feasibility_tolerance = 1e-12;
    /// Relative test for a new normal depending on the active ones (see file comment).
    double linear_dependence_tolerance = 1e-10;
    /// The Cholesky of H is trusted when every pivot^2 > pd_tolerance * max(1, max H_ii).
    double pd_tolerance = 1e-12;
    /// H counts as positive semidefinite when lambda_min >= -psd_tolerance * max |lambda|.
    double psd_tolerance = 1e-5;
    /// Proximal weight for semidefinite H, relative to max(1, max H_ii).
    double proximal_rho = 1e-6;
    /// Outer proximal iterations at most (semidefinite H only).
    int max_proximal_iterations = 2000;
    /// Dense workspace cap: larger problems are refused (InvalidInput) before allocating.
    double memory_limit_mb = 4096.0;
    /// Use the previous solve's active set and factorization.
    bool warm_start = true;

    /// Reads keys max_iterations, time_limit_s, primal_tolerance, dual_tolerance, gap_tolerance,
    /// feasibility_tolerance, linear_dependence_tolerance, pd_tolerance, psd_tolerance,
    /// proximal_rho, max_proximal_iterations, memory_limit_mb, warm_start. Unknown keys, wrong types
    /// and out-of-range values give std::nullopt and a message in *error naming key, value and bound.
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
    /// True if every field is in range, else false with the reason in *error.
    bool isValid(std::string* error) const;
  };

  /// @throws std::invalid_argument if !options.isValid().
  ActiveSetSolver();
  explicit ActiveSetSolver(const Options& options);
  ~ActiveSetSolver() override;

  std::string_view name() const override { return "active-set"; }
  std::string libraryVersion() const override;
  void reserve(Eigen::Index n, Eigen::Index m) override;
  void resetWarmStart() override;
  bool supportsWarmStart() const override { return options_.warm_start; }

  const Options& options() const { return options_; }
  /// Number of constraints in the working set at the end of the last solve (equalities included).
  int activeSetSize() const { return q_; }
  /// True if the last solve used the proximal loop (H only semidefinite).
  bool usedProximal() const { return proximal_; }
  /// Bytes of dense workspace a problem of this size needs.
  static double workspaceBytes(Eigen::Index n, Eigen::Index m);

 protected:
  void solveImpl(const QpProblem& problem, QpResult& result) override { solveImpl(problem, {}, result); }
  void solveImpl(const QpProblem& problem, const QpDataChange& change, QpResult& result) override;
  const CommonOptions& common() const override { return common_; }

 private:
  /// What is still valid from the previous solve; each level implies the ones below it.
  enum class Level { Nothing, Hessian, Equalities, WorkingSet };

  // Constraint ids: [0, 2m) rows (id = 2 i + side), [2m, 2m + 2n) bounds; side 0 = lower
  // (normal +a, rhs lb), side 1 = upper (normal -a, rhs -ub).
  bool factorHessian(const QpProblem& p, QpResult& result);
  bool copyRows(const QpProblem& p, bool compare);
  bool zeroRowsFeasible(const QpProblem& p);
  bool collectEqualities(const QpProblem& p, bool rows_changed);
  void factorEqualities(const QpProblem& p);
  void equalityPoint(const QpProblem& p);
  void formExplicitFactorization();
  void readdPreviousInequalities(const QpProblem& p);
  void dropChangedInequalities(const QpProblem& p, bool rows_changed);

  double rhs(const QpProblem& p, int id) const;
  double normalDotX(int id) const;       // uses Ax_ / x_
  double normalAbsDotX(int id) const;    // sum |a_j x_j|, the roundoff scale of a'x
  void applyInverseFactor(int id, Eigen::Ref<Eigen::VectorXd> c) const;  // c = L^-1 n_id
  void forwardSubstitute(Eigen::Ref<Eigen::MatrixXd> M) const;            // M = L^-1 M
  void computeD(int id);                 // d_ = J' n_id
  bool dependentD() const;               // uses d_, q_
  void addConstraint(int id, bool equality, double multiplier);  // uses d_
  void dropConstraint(int k);
  void computeStep();                    // z_ = J2 d2, r_ = R^-1 d1
  void computeSubspacePoint(const QpProblem& p);  // x_, u_ from the working set and g_eff_
  void refineOnWorkingSet(const QpProblem& p);
  bool isValidInequality(const QpProblem& p, int id) const;
  int mostViolated(const QpProblem& p) const;
  bool dropNegativeMultipliers(const QpProblem& p, int& iterations);
  QpStatus runDual(const QpProblem& p, int& iterations);
  QpStatus checkDependentEqualities(const QpProblem& p);
  QpStatus proximalLoop(const QpProblem& p, int& iterations);
  bool unboundedDirection(const QpProblem& p);
  void writeCertificate(int violated_id, QpResult& result);
  void writeMultipliers(QpResult& result) const;
  void updateAx();
  bool pastDeadline() const;

  Options options_;
  CommonOptions common_;
  Eigen::Index n_ = -1, m_ = -1;
  int iteration_limit_ = 0;

  // Factorizations: L_ (Cholesky of H or H + rho I), V_/beta_/Req_ (compact equality QR: reflector
  // k in V_.col(k) rows k.., 2 / v'v in beta_(k)), J_ and R_ (the explicit GI factorization).
  Eigen::MatrixXd H_cache_, L_, V_, J_, R_, AT_, A_copy_;
  Eigen::VectorXd beta_, x_, u_, d_, z_, r_, w_, b_act_, g_eff_, Ax_, rownorm_, x_prox_, dx_;
  // Made in reserve() at its size (held by pointer: Eigen's solver does not copy cleanly before compute()).
  std::unique_ptr<Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>> eigen_;
  std::vector<int> active_, eq_ids_, new_eq_ids_, dep_eq_ids_, prev_ids_, skipped_;
  std::vector<unsigned char> is_eq_, zero_row_, row_changed_, in_active_;
  // Nonzero columns of row i: row_cols_[i n .. i n + row_nnz_[i]) (kept with AT_ by copyRows).
  std::vector<int> row_nnz_, row_cols_;
  Eigen::Index nnz_total_ = 0;
  bool sparseRow(int i) const { return 4 * row_nnz_[static_cast<std::size_t>(i)] <= n_; }
  int q_ = 0, q_eq_ = 0;
  int added_ = 0, dropped_ = 0, proximal_rounds_ = 0;
  Level level_ = Level::Nothing;
  bool explicit_ = false;  // J_ and R_ are formed (else only the compact equality QR)
  bool proximal_ = false;
  bool have_prev_x_ = false;
  double rho_ = 0.0;
  double deadline_ = 0.0;
  int certificate_id_ = -1;  // constraint whose violation the infeasibility certificate proves
  std::string_view infeasible_reason_;
};

}  // namespace telewalk::qp
