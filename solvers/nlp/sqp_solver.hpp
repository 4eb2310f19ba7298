#pragma once
/// @file sqp_solver.hpp
/// The in-house SQP. Each iteration at (x, y_g):
///  - B: the exact Hessian of the Lagrangian, or Gauss-Newton J_r' J_r, or a damped (Powell) BFGS
///    matrix (setting `hessian`), plus delta I with delta = hessian_regularization * max(1, max |B_ii|).
///    An exact Hessian that is not positive definite (Cholesky) first gets rho (J_A'J_A + I_B) over
///    the predicted active set (equality rows; rows and bounds with a nonzero multiplier that hold
///    with equality at x; rho grown
///    tenfold; the QP's linear term corrected so that its minimiser and multipliers on that face are
///    unchanged: the exact SQP step when the prediction holds and the Hessian is positive definite on
///    the face's null space, as near a solution), else delta grown tenfold;
///  - the QP  min 1/2 d'Bd + grad f'd  s.t.  g_lower - g <= J d <= g_upper - g,
///            x_lower - x <= d <= x_upper - x
///    solved by any qp::QpSolver (qp::makeSolver(qp_solver), "active-set" by default; its settings
///    come as keys "qp.<key>"), warm-started between iterations and between solves (one QP object);
///  - a backtracking line search on the l1 merit f + mu sum(violation of g), mu >= 2 ||y_QP||_inf,
///    Armijo on the merit's directional derivative, with one second-order correction (the same QP,
///    H and A unchanged, bounds shifted by the constraint curvature) when the full step is refused;
///  - y moves with the step towards the QP's multipliers (y += alpha (y_QP - y)).
/// Converged when the project's residuals at (x, y) pass the tolerances (checked on every iterate,
/// from the values the line search already evaluated). Iterates stay inside the variable bounds.
/// real_time_iterations = k (k >= 1): k steps per solve, then status RealTimeIteration (Solved if
/// the residuals already pass before a step); the MPC gives it its previous solution shifted by one
/// knot. A QP that is infeasible is reported as Infeasible (the linearised constraints are
/// inconsistent at this iterate: a local verdict for nonlinear constraints).
/// No heap allocation inside solve() after the first solve at a size (tested; recording QPs too).

#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/qp_problem.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/qp_solver.hpp"

#include <Eigen/Cholesky>

#include <memory>
#include <optional>

namespace telewalk::nlp {

class SqpSolver final : public NlpSolver {
 public:
  struct Options {
    int max_iterations = 100;  ///< SQP steps per solve
    double time_limit_s = std::numeric_limits<double>::infinity();
    /// 1e-9 as the active-set QP's: Newton steps make the last digits cheap (3.4 instead of 2.7
    /// iterations on the unicycle MPC's records), and at 1e-6 the objective was within 1e-6 of
    /// Ipopt's on 174 of 200 records only (all 200 at 1e-9). Gauss-Newton converges linearly: an MPC
    /// in that mode may want 1e-6.
    double tolerance = 1e-9;
    double constraint_violation_tolerance = 1e-9;
    std::string qp_solver = "active-set";
    qp::SolverSettings qp_settings;   ///< from keys "qp.<key>"
    std::string hessian = "auto";     ///< auto (exact, else Gauss-Newton, else BFGS), exact, gauss-newton, bfgs
    int real_time_iterations = 0;     ///< 0: off; k >= 1: k steps per solve
    double hessian_regularization = 1e-8;  ///< smallest delta, relative to max(1, max |B_ii|)
    double armijo = 1e-4;                  ///< sufficient decrease of the merit
    double backtracking = 0.5;             ///< step shrink factor
    int max_line_search_steps = 40;
    bool second_order_correction = true;
    bool warm_start = true;          ///< keep the QP working set and the BFGS matrix between solves
    /// > 0: keep up to this many QP subproblems (with their results) in a qp::QpRecorder, sized at
    /// the first solve; writeRecordedQps() writes them for `telewalk bench solvers` (the index's
    /// time_s column holds the NLP solve's number, 1, 2, ...). 0: off.
    int record_qp_capacity = 0;
    bool verbose = false;            ///< one line per iteration on stderr (for diagnosis, not the loop)

    /// Keys: the four common ones, qp_solver, hessian, real_time_iterations, hessian_regularization,
    /// armijo, backtracking, max_line_search_steps, second_order_correction, warm_start,
    /// record_qp_capacity, verbose, and qp.<key> (checked by the QP backend when the solver is made).
    static std::optional<Options> fromSettings(const SolverSettings& settings, std::string* error);
  };

  /// @throws std::invalid_argument if the QP backend cannot be made from qp_solver / qp_settings.
  SqpSolver();
  explicit SqpSolver(const Options& options);
  ~SqpSolver() override;

  std::string_view name() const override { return "sqp"; }
  std::string libraryVersion() const override;
  void resetWarmStart() override;

  const Options& options() const { return options_; }
  /// The QP backend (e.g. to read its last result).
  const qp::QpSolver& qpSolver() const { return *qp_; }

  /// Writes the recorded QP subproblems (record_qp_capacity > 0) into `dir` as a qp::QpRecorder
  /// folder (index.csv, qp_NNNNNN.mat), which `telewalk bench solvers --problems dir` replays. QPs of
  /// another size than the first solve's are counted as dropped. Returns the number written.
  /// @throws std::runtime_error on an I/O error.
  std::size_t writeRecordedQps(const std::string& dir) const;

 protected:
  void solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& result) override;
  const NlpCommonOptions& common() const override { return common_; }

 private:
  enum class Hessian { Exact, GaussNewton, Bfgs };
  void resize(const NlpStructure& s);
  bool evaluateDerivatives(NlpProblem& problem, const Eigen::VectorXd& x);
  bool buildHessian(NlpProblem& problem, const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g);
  void scatterJacobian(const NlpStructure& s);
  void predictActiveSet(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g,
                        const Eigen::VectorXd& y_x);
  void augmentationShift(const NlpStructure& s);
  double violationL1(const NlpStructure& s, const Eigen::VectorXd& g) const;
  void updateBfgs(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g);

  Options options_;
  NlpCommonOptions common_;
  std::unique_ptr<qp::QpSolver> qp_;
  std::unique_ptr<qp::QpRecorder> recorder_;
  Hessian hessian_ = Hessian::Bfgs;
  int n_ = -1, m_ = -1;
  bool bfgs_valid_ = false;
  long solve_count_ = 0;
  double last_delta_ = 0.0;  // the regularisation of the last Hessian (verbose output)
  double rho_ = 0.0;         // weight of J_A'J_A + I_B added to the last exact Hessian
  double rho_hint_ = 0.0;    // the last rho that made it positive definite (0: none needed)
  // The predicted active rows and bounds (side: 0 none, +1 upper, -1 lower, 2 equality), their 0/1
  // weights, and the pattern of J'J over all rows (weighted per row at evaluation).
  std::vector<signed char> row_side_, bound_side_;
  Eigen::VectorXd row_weight_, bound_weight_;
  int num_active_ = 0;
  GaussNewtonHessian constraint_jtj_;
  Eigen::VectorXd jtj_values_;
  // The patterns the buffers were sized for (another structure resizes).
  struct Patterns {
    Eigen::VectorXi jacobian_rows, jacobian_cols, hessian_rows, hessian_cols, residual_rows, residual_cols;
  } cached_;
  bool jtj_written_ = false;  // H holds J'J entries outside the Hessian's pattern (clear before reuse)

  qp::QpProblem qp_problem_;
  GaussNewtonHessian gauss_newton_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd bfgs_;
  Eigen::VectorXd gradient_, g_, jacobian_values_, hessian_values_, residual_values_, gauss_newton_values_;
  Eigen::VectorXd d_, x_trial_, g_trial_, y_g_step_, y_x_step_, jd_, jty_;
  Eigen::VectorXd x_old_, gradient_old_, jacobian_values_old_, bfgs_s_, bfgs_y_, bfgs_bs_;
};

}  // namespace telewalk::nlp
