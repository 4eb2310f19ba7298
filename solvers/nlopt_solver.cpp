#include "solvers/nlopt_solver.hpp"

#include "solvers/empty_qp.hpp"
#include "solvers/multiplier_estimate.hpp"

#include "solvers/nlopt_run.hpp"

#include <cmath>
#include <vector>

namespace telewalk::qp {

namespace {

struct RowSide {
  Eigen::Index row;
  double sign;   // c = sign * (a'x) - sign * bound <= 0
  double bound;
};

struct NloptData {
  const QpProblem* problem;
  std::vector<Eigen::Index> eq_rows;
  std::vector<RowSide> ineq;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  const auto xv = Eigen::Map<const Eigen::VectorXd>(x, n);
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n).noalias() = d->problem->H * xv + d->problem->g;
  return d->problem->objective(xv);
}

// Row-major gradients: grad[i * n + j] = d c_i / d x_j.
void equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  const auto xv = Eigen::Map<const Eigen::VectorXd>(x, n);
  for (unsigned k = 0; k < m; ++k) {
    const Eigen::Index i = d->eq_rows[k];
    result[k] = d->problem->A.row(i).dot(xv) - d->problem->lbA(i);
    if (grad != nullptr) {
      for (unsigned j = 0; j < n; ++j) grad[k * n + j] = d->problem->A(i, j);
    }
  }
}

void inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  const auto xv = Eigen::Map<const Eigen::VectorXd>(x, n);
  for (unsigned k = 0; k < m; ++k) {
    const RowSide& s = d->ineq[k];
    result[k] = s.sign * (d->problem->A.row(s.row).dot(xv) - s.bound);
    if (grad != nullptr) {
      for (unsigned j = 0; j < n; ++j) grad[k * n + j] = s.sign * d->problem->A(s.row, j);
    }
  }
}

}  // namespace

std::optional<NloptSlsqpSolver::Options> NloptSlsqpSolver::Options::fromSettings(
    const SolverSettings& settings, std::string* error) {
  Options o;
  SettingsReader reader(settings, "nlopt-slsqp");
  readCommonOptions(reader, o);
  reader.read("ftol_rel", o.ftol_rel, 0.0, 1.0);
  reader.read("xtol_rel", o.xtol_rel, 0.0, 1.0);
  reader.read("constraint_tolerance", o.constraint_tolerance, 0.0, 1.0);
  reader.read("active_tolerance", o.active_tolerance, 0.0, 1.0);
  reader.read("warm_start", o.warm_start);
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

NloptSlsqpSolver::NloptSlsqpSolver(const Options& options) : options_(options) {
  common_ = commonOptionsOf(options_);
}

NloptSlsqpSolver::NloptSlsqpSolver() : NloptSlsqpSolver(Options{}) {}

NloptSlsqpSolver::~NloptSlsqpSolver() = default;

void NloptSlsqpSolver::reserve(Eigen::Index n, Eigen::Index) {
  x_prev_.setZero(n);
  have_x_ = false;
}

void NloptSlsqpSolver::solveImpl(const QpProblem& p, QpResult& result) {
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  if (n == 0) {  // NLopt refuses a problem without variables ("NULL args")
    solveEmptyQp(p, result, "nlopt-slsqp");
    return;
  }
  NloptData data{&p, {}, {}};
  for (Eigen::Index i = 0; i < m; ++i) {
    if (p.lbA(i) == p.ubA(i)) {
      data.eq_rows.push_back(i);
      continue;
    }
    if (!isInfiniteBound(p.lbA(i))) data.ineq.push_back({i, -1.0, p.lbA(i)});
    if (!isInfiniteBound(p.ubA(i))) data.ineq.push_back({i, 1.0, p.ubA(i)});
  }
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  std::vector<double> lb(static_cast<std::size_t>(n)), ub(static_cast<std::size_t>(n)), x(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    lb[static_cast<std::size_t>(j)] = isInfiniteBound(p.lb(j)) ? -HUGE_VAL : p.lb(j);
    ub[static_cast<std::size_t>(j)] = isInfiniteBound(p.ub(j)) ? HUGE_VAL : p.ub(j);
    double v = (options_.warm_start && have_x_ && x_prev_.size() == n) ? x_prev_(j) : 0.0;
    x[static_cast<std::size_t>(j)] = std::min(std::max(v, lb[static_cast<std::size_t>(j)]), ub[static_cast<std::size_t>(j)]);
  }
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  opt.set_min_objective(objective, &data);
  if (!data.eq_rows.empty()) {
    opt.add_equality_mconstraint(equalities, &data,
                                 std::vector<double>(data.eq_rows.size(), options_.constraint_tolerance));
  }
  if (!data.ineq.empty()) {
    opt.add_inequality_mconstraint(inequalities, &data,
                                   std::vector<double>(data.ineq.size(), options_.constraint_tolerance));
  }
  double f = 0.0;
  const NloptRun run = runNlopt(opt, x, f, options_.ftol_rel, options_.xtol_rel, options_.max_iterations,
                                options_.time_limit_s);
  result.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  result.iterations = opt.get_numevals();
  estimateMultipliers(p, result.x, options_.active_tolerance, result.y_A, result.y_bounds);
  constexpr QpStatus kStatus[] = {QpStatus::Solved, QpStatus::IterationLimit, QpStatus::TimeLimit,
                                  QpStatus::NumericalFailure};
  result.status = kStatus[static_cast<int>(run.outcome)];
  result.message = run.message;
  x_prev_ = result.x;
  have_x_ = true;
}

NloptRun runNlopt(nlopt::opt& opt, std::vector<double>& x, double& f, double ftol_rel, double xtol_rel,
                  int max_evaluations, double time_limit_s) {
  opt.set_ftol_rel(ftol_rel);
  opt.set_xtol_rel(xtol_rel);
  opt.set_maxeval(max_evaluations);
  if (std::isfinite(time_limit_s)) opt.set_maxtime(time_limit_s);
  nlopt::result code = nlopt::FAILURE;
  std::string failure;
  try {
    code = opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    code = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::exception& e) {
    failure = e.what();
    code = nlopt::FAILURE;
  }
  const std::string number = std::to_string(static_cast<int>(code));
  switch (code) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return {NloptOutcome::Converged, "nlopt-slsqp: converged (nlopt result " + number + ")"};
    case nlopt::ROUNDOFF_LIMITED: return {NloptOutcome::Converged, "nlopt-slsqp: roundoff limited"};
    case nlopt::MAXEVAL_REACHED: return {NloptOutcome::MaxEvaluations, "nlopt-slsqp: maxeval reached"};
    case nlopt::MAXTIME_REACHED: return {NloptOutcome::MaxTime, "nlopt-slsqp: maxtime reached"};
    default: return {NloptOutcome::Failed, "nlopt-slsqp: failed (nlopt result " + number + ") " + failure};
  }
}

// The version is a compile-time fact of the package built against.
std::string nloptLibraryVersion() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt::version(major, minor, bugfix);
  return "NLopt " + std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix);
}

std::string NloptSlsqpSolver::libraryVersion() const { return nloptLibraryVersion(); }

}  // namespace telewalk::qp
