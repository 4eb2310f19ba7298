#include "solvers/ipopt_solver.hpp"

#include "solvers/ipopt_outcome.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpTNLP.hpp>
#include <coin/IpoptConfig.h>

#include <cmath>

namespace telewalk::qp {

namespace {

constexpr double kIpoptInf = 2e19;  // > Ipopt's nlp_{lower,upper}_bound_inf (1e19)

double toIpopt(double bound) {
  if (isInfiniteBound(bound)) return bound > 0 ? kIpoptInf : -kIpoptInf;
  return bound;
}

// The QP as an Ipopt TNLP: dense Jacobian A, dense lower triangle of H.
class QpTnlp final : public Ipopt::TNLP {
 public:
  const QpProblem* problem = nullptr;
  Eigen::VectorXd x, y_A, z_L, z_U;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  int iterations = 0;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = static_cast<Ipopt::Index>(problem->numVariables());
    m = static_cast<Ipopt::Index>(problem->numConstraints());
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (Ipopt::Index j = 0; j < n; ++j) {
      x_l[j] = toIpopt(problem->lb(j));
      x_u[j] = toIpopt(problem->ub(j));
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = toIpopt(problem->lbA(i));
      g_u[i] = toIpopt(problem->ubA(i));
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x0, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) {
      for (Ipopt::Index j = 0; j < n; ++j) {
        double v = 0.0;
        if (!isInfiniteBound(problem->lb(j))) v = std::max(v, problem->lb(j));
        if (!isInfiniteBound(problem->ub(j))) v = std::min(v, problem->ub(j));
        x0[j] = v;
      }
    }
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* xv, bool, Ipopt::Number& f) override {
    f = problem->objective(Eigen::Map<const Eigen::VectorXd>(xv, n));
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* xv, bool, Ipopt::Number* grad) override {
    Eigen::Map<Eigen::VectorXd>(grad, n).noalias() =
        problem->H * Eigen::Map<const Eigen::VectorXd>(xv, n) + problem->g;
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* xv, bool, Ipopt::Index m, Ipopt::Number* gv) override {
    if (m > 0) {
      Eigen::Map<Eigen::VectorXd>(gv, m).noalias() = problem->A * Eigen::Map<const Eigen::VectorXd>(xv, n);
    }
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < m; ++i) {
      for (Ipopt::Index j = 0; j < n; ++j, ++k) {
        if (values == nullptr) {
          irow[k] = i;
          jcol[k] = j;
        } else {
          values[k] = problem->A(i, j);
        }
      }
    }
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* irow, Ipopt::Index* jcol,
              Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < n; ++i) {
      for (Ipopt::Index j = 0; j <= i; ++j, ++k) {
        if (values == nullptr) {
          irow[k] = i;
          jcol[k] = j;
        } else {
          values[k] = obj_factor * problem->H(i, j);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn st, Ipopt::Index n, const Ipopt::Number* xv,
                         const Ipopt::Number* zl, const Ipopt::Number* zu, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    x = Eigen::Map<const Eigen::VectorXd>(xv, n);
    z_L = Eigen::Map<const Eigen::VectorXd>(zl, n);
    z_U = Eigen::Map<const Eigen::VectorXd>(zu, n);
    y_A = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    iterations = ip_data != nullptr ? static_cast<int>(ip_data->iter_count()) : 0;
  }
};

}  // namespace

std::optional<IpoptSolver::Options> IpoptSolver::Options::fromSettings(const SolverSettings& settings,
                                                                      std::string* error) {
  Options o;
  SettingsReader reader(settings, "ipopt");
  readCommonOptions(reader, o);
  reader.read("tol", o.tol, 1e-14, 1.0);
  reader.read("bound_relax_factor", o.bound_relax_factor, 0.0, 1e-2);
  reader.read("print_level", o.print_level, 0, 12);
  reader.read("linear_solver", o.linear_solver, {"mumps", "ma27", "ma57", "ma86", "ma97", "pardiso"});
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<QpTnlp> nlp;
  bool initialized = false;
};

IpoptSolver::IpoptSolver(const Options& options) : options_(options), impl_(std::make_unique<Impl>()) {
  common_ = commonOptionsOf(options_);
  impl_->app = IpoptApplicationFactory();
  impl_->nlp = new QpTnlp();
  auto& opt = *impl_->app->Options();
  opt.SetIntegerValue("print_level", options_.print_level);
  opt.SetStringValue("sb", "yes");
  opt.SetStringValue("hessian_constant", "yes");
  opt.SetStringValue("jac_c_constant", "yes");
  opt.SetStringValue("jac_d_constant", "yes");
  opt.SetNumericValue("tol", options_.tol);
  opt.SetNumericValue("bound_relax_factor", options_.bound_relax_factor);
  opt.SetIntegerValue("max_iter", options_.max_iterations);
  opt.SetStringValue("linear_solver", options_.linear_solver);
  opt.SetStringValue("mu_strategy", "adaptive");
  if (std::isfinite(options_.time_limit_s)) opt.SetNumericValue("max_cpu_time", options_.time_limit_s);
  impl_->initialized = impl_->app->Initialize() == Ipopt::Solve_Succeeded;
}

IpoptSolver::IpoptSolver() : IpoptSolver(Options{}) {}

IpoptSolver::~IpoptSolver() = default;

void IpoptSolver::reserve(Eigen::Index, Eigen::Index) {}

void IpoptSolver::solveImpl(const QpProblem& problem, QpResult& result) {
  if (!impl_->initialized) {
    result.status = QpStatus::NumericalFailure;
    result.message = "ipopt: IpoptApplication::Initialize failed";
    return;
  }
  QpTnlp& nlp = *impl_->nlp;
  nlp.problem = &problem;
  nlp.status = Ipopt::INTERNAL_ERROR;
  nlp.x.resize(0);
  const Ipopt::ApplicationReturnStatus app_status = impl_->app->OptimizeTNLP(impl_->nlp);
  nlp.problem = nullptr;
  if (nlp.x.size() == problem.numVariables()) {
    result.x = nlp.x;
    result.y_A = nlp.y_A;
    result.y_bounds = nlp.z_U - nlp.z_L;
  }
  result.iterations = nlp.iterations;
  const IpoptRun run = ipoptOutcome(nlp.status, app_status);
  constexpr QpStatus kStatus[] = {QpStatus::Solved,     QpStatus::IterationLimit, QpStatus::TimeLimit,
                                  QpStatus::Infeasible, QpStatus::DualInfeasible, QpStatus::NumericalFailure};
  result.status = kStatus[static_cast<int>(run.outcome)];
  result.message = run.message;
}

IpoptRun ipoptOutcome(Ipopt::SolverReturn status, Ipopt::ApplicationReturnStatus app_status) {
  switch (status) {
    case Ipopt::SUCCESS: return {IpoptOutcome::Solved, "ipopt: optimal solution found"};
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return {IpoptOutcome::Solved, "ipopt: solved to acceptable level"};
    case Ipopt::MAXITER_EXCEEDED: return {IpoptOutcome::MaxIterations, "ipopt: maximum number of iterations exceeded"};
    case Ipopt::CPUTIME_EXCEEDED: return {IpoptOutcome::TimeLimit, "ipopt: maximum CPU time exceeded"};
    case Ipopt::LOCAL_INFEASIBILITY:
      return {IpoptOutcome::Infeasible, "ipopt: converged to a point of local infeasibility"};
    case Ipopt::DIVERGING_ITERATES:
      return {IpoptOutcome::Diverging, "ipopt: iterates diverging (problem may be unbounded)"};
    default:
      return {IpoptOutcome::Failed, "ipopt: failed (SolverReturn " + std::to_string(static_cast<int>(status)) +
                                        ", ApplicationReturnStatus " + std::to_string(static_cast<int>(app_status)) + ")"};
  }
}

// The version is a compile-time fact of the package built against.
std::string IpoptSolver::libraryVersion() const { return std::string("Ipopt ") + IPOPT_VERSION; }

}  // namespace telewalk::qp
