#include "solvers/ceres_solver.hpp"

#include "solvers/empty_qp.hpp"
#include "solvers/multiplier_estimate.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <vector>

namespace telewalk::qp {

namespace {

struct ConstraintSide {
  Eigen::Index row;
  int kind;  // 0 equality (a'x - b), -1 lower hinge max(0, b - a'x), +1 upper hinge max(0, a'x - b)
  double bound;
  bool held = false;  // hinge held as an equality residual in this round (active-set outer loop)
};

// Residuals: [L'x + c (n); sqrt(w) * constraint terms (k)].
class QpCost final : public ceres::CostFunction {
 public:
  QpCost(const Eigen::MatrixXd& Lt, const Eigen::VectorXd& c, const QpProblem& p,
         const std::vector<ConstraintSide>& sides, double sqrt_w)
      : Lt_(Lt), c_(c), p_(p), sides_(sides), sqrt_w_(sqrt_w) {
    set_num_residuals(static_cast<int>(Lt.rows() + static_cast<Eigen::Index>(sides_.size())));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(Lt.cols()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Index n = Lt_.cols();
    const auto x = Eigen::Map<const Eigen::VectorXd>(parameters[0], n);
    const auto k = static_cast<Eigen::Index>(sides_.size());
    Eigen::Map<Eigen::VectorXd> r(residuals, n + k);
    r.head(n).noalias() = Lt_ * x + c_;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    if (jac) {
      Eigen::Map<RowMajor> Jm(jacobians[0], n + k, n);
      Jm.topRows(n) = Lt_;
    }
    for (Eigen::Index s = 0; s < k; ++s) {
      const ConstraintSide& cs = sides_[static_cast<std::size_t>(s)];
      const double v = p_.A.row(cs.row).dot(x) - cs.bound;
      double value = 0.0;
      double slope = 0.0;
      if (cs.kind == 0 || cs.held) {
        value = v;
        slope = 1.0;
      } else if (cs.kind < 0 && v < 0.0) {
        value = -v;
        slope = -1.0;
      } else if (cs.kind > 0 && v > 0.0) {
        value = v;
        slope = 1.0;
      }
      r(n + s) = sqrt_w_ * value;
      if (jac) {
        Eigen::Map<RowMajor> Jm(jacobians[0], n + k, n);
        Jm.row(n + s) = (sqrt_w_ * slope) * p_.A.row(cs.row);
      }
    }
    return true;
  }

 private:
  const Eigen::MatrixXd& Lt_;
  const Eigen::VectorXd& c_;
  const QpProblem& p_;
  const std::vector<ConstraintSide>& sides_;
  double sqrt_w_;
};

}  // namespace

std::optional<CeresQpSolver::Options> CeresQpSolver::Options::fromSettings(const SolverSettings& settings,
                                                                          std::string* error) {
  Options o;
  SettingsReader reader(settings, "ceres");
  readCommonOptions(reader, o);
  reader.read("constraint_weight", o.constraint_weight, 1.0, 1e16);
  reader.read("hessian_regularization", o.hessian_regularization, 0.0, 1.0);
  reader.read("function_tolerance", o.function_tolerance, 0.0, 1.0);
  reader.read("gradient_tolerance", o.gradient_tolerance, 0.0, 1.0);
  reader.read("parameter_tolerance", o.parameter_tolerance, 0.0, 1.0);
  reader.read("active_tolerance", o.active_tolerance, 0.0, 1.0);
  reader.read("warm_start", o.warm_start);
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

CeresQpSolver::CeresQpSolver(const Options& options) : options_(options) {
  common_ = commonOptionsOf(options_);
}

CeresQpSolver::CeresQpSolver() : CeresQpSolver(Options{}) {}

CeresQpSolver::~CeresQpSolver() = default;

void CeresQpSolver::reserve(Eigen::Index n, Eigen::Index) {
  x_prev_.setZero(n);
  have_x_ = false;
}

void CeresQpSolver::solveImpl(const QpProblem& p, QpResult& result) {
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  if (n == 0) {  // Ceres aborts on a parameter block of size 0
    solveEmptyQp(p, result, "ceres");
    return;
  }
  double max_diag = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(p.H(i, i)));
  Eigen::MatrixXd Hr = p.H;
  Hr.diagonal().array() += options_.hessian_regularization * max_diag;
  Eigen::LLT<Eigen::MatrixXd> llt(Hr);
  if (llt.info() != Eigen::Success) {
    result.status = QpStatus::InvalidInput;
    result.message = "invalid input: ceres: H + eps I is not positive definite (H indefinite?)";
    return;
  }
  const Eigen::MatrixXd Lt = llt.matrixU();              // L'
  const Eigen::VectorXd c = llt.matrixL().solve(p.g);    // L^-1 g
  std::vector<ConstraintSide> sides;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (p.lbA(i) == p.ubA(i)) {
      sides.push_back({i, 0, p.lbA(i)});
      continue;
    }
    if (!isInfiniteBound(p.lbA(i))) sides.push_back({i, -1, p.lbA(i)});
    if (!isInfiniteBound(p.ubA(i))) sides.push_back({i, 1, p.ubA(i)});
  }
  std::vector<double> x(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    double v = (options_.warm_start && have_x_ && x_prev_.size() == n) ? x_prev_(j) : 0.0;
    if (!isInfiniteBound(p.lb(j))) v = std::max(v, p.lb(j));
    if (!isInfiniteBound(p.ub(j))) v = std::min(v, p.ub(j));
    x[static_cast<std::size_t>(j)] = v;
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  so.max_num_iterations = options_.max_iterations;
  if (std::isfinite(options_.time_limit_s)) so.max_solver_time_in_seconds = options_.time_limit_s;
  so.function_tolerance = options_.function_tolerance;
  so.gradient_tolerance = options_.gradient_tolerance;
  so.parameter_tolerance = options_.parameter_tolerance;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  // Ceres' projected trust-region step can stall on an active bound. So: solve, then hold the
  // variables that sit on a bound with the gradient pushing outwards constant (SubsetManifold) and
  // solve again, until that set repeats (at most bound_rounds rounds).
  // Penalty continuation: the weight grows x100 per round from 1e2 to constraint_weight (a large
  // weight from the start makes the hinge problem stiff and the trust region crawl).
  std::vector<int> fixed, previous;
  for (Eigen::Index j = 0; j < n; ++j)
    if (p.lb(j) == p.ub(j)) fixed.push_back(static_cast<int>(j));  // lb == ub: held from the start
  int total_iterations = 0;
  double weight = std::min(1e2, options_.constraint_weight);
  for (int round = 0; round < 30; ++round) {
    const double sqrt_w = std::sqrt(weight);
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(new QpCost(Lt, c, p, sides, sqrt_w), nullptr, x.data());
    // A fixed variable (lb == ub: Ceres refuses such a bound as infeasible) is held at its value by
    // the manifold instead (it is in `fixed` from the start, x already equals its bound).
    for (Eigen::Index j = 0; j < n; ++j) {
      if (p.lb(j) == p.ub(j)) continue;
      if (!isInfiniteBound(p.lb(j))) problem.SetParameterLowerBound(x.data(), static_cast<int>(j), p.lb(j));
      if (!isInfiniteBound(p.ub(j))) problem.SetParameterUpperBound(x.data(), static_cast<int>(j), p.ub(j));
    }
    if (static_cast<Eigen::Index>(fixed.size()) == n) break;
    if (!fixed.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(static_cast<int>(n), fixed));
    ceres::Solve(so, &problem, &summary);
    total_iterations += static_cast<int>(summary.iterations.size());
    if (summary.termination_type == ceres::FAILURE) break;
    // Gradient of the penalized objective at x.
    const auto xv = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
    Eigen::VectorXd grad = p.H * xv + p.g;
    for (const ConstraintSide& cs : sides) {
      const double v = p.A.row(cs.row).dot(xv) - cs.bound;
      double y = 0.0;
      if (cs.kind == 0 || cs.held || (cs.kind < 0 && v < 0.0) || (cs.kind > 0 && v > 0.0)) {
        y = weight * v;
      }
      grad += y * p.A.row(cs.row).transpose();
    }
    // Hinges: a violated one is held as an equality next round; a held one whose multiplier has the
    // wrong sign (the row wants to leave its bound) is released.
    bool rows_changed = false;
    for (ConstraintSide& cs : sides) {
      if (cs.kind == 0) continue;
      const double v = p.A.row(cs.row).dot(xv) - cs.bound;
      const bool violated = (cs.kind < 0 && v < 0.0) || (cs.kind > 0 && v > 0.0);
      const bool hold = cs.held ? violated : violated;
      if (hold != cs.held) {
        cs.held = hold;
        rows_changed = true;
      }
    }
    previous = fixed;
    fixed.clear();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (p.lb(j) == p.ub(j)) {
        fixed.push_back(static_cast<int>(j));
        continue;
      }
      const bool at_lb = !isInfiniteBound(p.lb(j)) && xv(j) <= p.lb(j) && grad(j) > 0.0;
      const bool at_ub = !isInfiniteBound(p.ub(j)) && xv(j) >= p.ub(j) && grad(j) < 0.0;
      if (at_lb || at_ub) fixed.push_back(static_cast<int>(j));
    }
    if (fixed == previous && !rows_changed && weight >= options_.constraint_weight) break;
    weight = std::min(weight * 100.0, options_.constraint_weight);
  }
  result.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  result.iterations = total_iterations;
  estimateMultipliers(p, result.x, options_.active_tolerance, result.y_A, result.y_bounds);
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
      result.status = QpStatus::Solved;
      result.message = "ceres: converged (approximate penalty solution)";
      break;
    case ceres::NO_CONVERGENCE:
      result.status = summary.total_time_in_seconds >= so.max_solver_time_in_seconds
                          ? QpStatus::TimeLimit
                          : QpStatus::IterationLimit;
      result.message = "ceres: " + summary.message;
      break;
    default:
      result.status = QpStatus::NumericalFailure;
      result.message = "ceres: " + summary.message;
      break;
  }
  x_prev_ = result.x;
  have_x_ = true;
}

// The version is a compile-time fact of the package built against.
std::string CeresQpSolver::libraryVersion() const { return std::string("Ceres ") + CERES_VERSION_STRING; }

}  // namespace telewalk::qp
