#include "solvers/nlp/ipopt_nlp_solver.hpp"

#include "solvers/ipopt_outcome.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpTNLP.hpp>
#include <coin/IpoptConfig.h>

#include <algorithm>
#include <cmath>

namespace telewalk::nlp {

namespace {

constexpr double kIpoptInf = 2e19;  // > Ipopt's nlp_{lower,upper}_bound_inf (1e19)

double toIpopt(double bound) {
  if (isInfiniteBound(bound)) return bound > 0 ? kIpoptInf : -kIpoptInf;
  return bound;
}

using Map = Eigen::Map<Eigen::VectorXd>;
using ConstMap = Eigen::Map<const Eigen::VectorXd>;

// The caller's NlpProblem as an Ipopt TNLP. Ipopt passes raw arrays; the problem takes
// Eigen::VectorXd, so x and lambda are copied into members (sized once, no allocation after).
class NlpTnlp final : public Ipopt::TNLP {
 public:
  enum class Hessian { Exact, GaussNewton, LimitedMemory };
  NlpProblem* problem = nullptr;
  const NlpStructure* s = nullptr;
  Hessian hessian = Hessian::LimitedMemory;
  GaussNewtonHessian gauss_newton;
  bool init_multipliers = false;
  const Eigen::VectorXd* x0 = nullptr;
  const Eigen::VectorXd* y_g0 = nullptr;
  const Eigen::VectorXd* y_x0 = nullptr;
  Eigen::VectorXd x, lambda, residual_values;
  // Results.
  Eigen::VectorXd x_out, lambda_out, z_l, z_u;
  bool finalized = false;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  int iterations = 0;

  void setX(const Ipopt::Number* xv) { x = ConstMap(xv, s->n()); }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = s->n();
    m = s->m();
    nnz_jac = s->dimensions.jacobian_nonzeros;
    nnz_h = hessian == Hessian::Exact ? s->dimensions.hessian_nonzeros
            : hessian == Hessian::GaussNewton ? gauss_newton.nonzeros()
                                              : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (Ipopt::Index j = 0; j < n; ++j) {
      x_l[j] = toIpopt(s->x_lower(j));
      x_u[j] = toIpopt(s->x_upper(j));
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = toIpopt(s->g_lower(i));
      g_u[i] = toIpopt(s->g_upper(i));
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* xv, bool init_z, Ipopt::Number* zl,
                          Ipopt::Number* zu, Ipopt::Index m, bool init_lambda, Ipopt::Number* lam) override {
    if (init_x) Map(xv, n) = *x0;
    if (init_z) {
      for (Ipopt::Index j = 0; j < n; ++j) {
        zl[j] = std::max(-(*y_x0)(j), 0.0);
        zu[j] = std::max((*y_x0)(j), 0.0);
      }
    }
    if (init_lambda) Map(lam, m) = *y_g0;
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* xv, bool, Ipopt::Number& f) override {
    setX(xv);
    return problem->cost(x, f);
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* xv, bool, Ipopt::Number* grad) override {
    setX(xv);
    return problem->costGradient(x, Map(grad, n));
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* xv, bool, Ipopt::Index m, Ipopt::Number* gv) override {
    setX(xv);
    return problem->constraints(x, Map(gv, m));
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* xv, bool, Ipopt::Index, Ipopt::Index nele, Ipopt::Index* irow,
                  Ipopt::Index* jcol, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (Ipopt::Index k = 0; k < nele; ++k) {
        irow[k] = s->jacobian_rows(k);
        jcol[k] = s->jacobian_cols(k);
      }
      return true;
    }
    setX(xv);
    return problem->jacobianValues(x, Map(values, nele));
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* xv, bool, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lam, bool, Ipopt::Index nele, Ipopt::Index* irow, Ipopt::Index* jcol,
              Ipopt::Number* values) override {
    if (values == nullptr) {
      for (Ipopt::Index k = 0; k < nele; ++k) {
        // Ipopt wants the lower triangle too (row >= col).
        irow[k] = hessian == Hessian::Exact ? s->hessian_rows(k) : gauss_newton.rows()[static_cast<std::size_t>(k)];
        jcol[k] = hessian == Hessian::Exact ? s->hessian_cols(k) : gauss_newton.cols()[static_cast<std::size_t>(k)];
      }
      return true;
    }
    setX(xv);
    if (hessian == Hessian::Exact) {
      lambda = ConstMap(lam, m);
      return problem->hessianValues(x, obj_factor, lambda, Map(values, nele));
    }
    if (!problem->residualJacobianValues(x, residual_values)) return false;
    gauss_newton.values(residual_values, obj_factor, Map(values, nele));
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn st, Ipopt::Index n, const Ipopt::Number* xv, const Ipopt::Number* zl,
                         const Ipopt::Number* zu, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lam,
                         Ipopt::Number, const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    finalized = true;
    x_out = ConstMap(xv, n);
    z_l = ConstMap(zl, n);
    z_u = ConstMap(zu, n);
    lambda_out = ConstMap(lam, m);
    iterations = ip_data != nullptr ? static_cast<int>(ip_data->iter_count()) : 0;
  }
};

}  // namespace

std::optional<IpoptNlpSolver::Options> IpoptNlpSolver::Options::fromSettings(const SolverSettings& settings,
                                                                            std::string* error) {
  Options o;
  SettingsReader reader(settings, "ipopt");
  readNlpCommonOptions(reader, o);
  reader.read("tol", o.tol, 1e-14, 1.0);
  reader.read("hessian", o.hessian, {"auto", "limited-memory"});
  reader.read("mu_strategy", o.mu_strategy, {"adaptive", "monotone"});
  reader.read("bound_relax_factor", o.bound_relax_factor, 0.0, 1e-2);
  reader.read("print_level", o.print_level, 0, 12);
  reader.read("linear_solver", o.linear_solver, {"mumps", "ma27", "ma57", "ma86", "ma97", "pardiso"});
  reader.read("warm_start", o.warm_start);
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

struct IpoptNlpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<NlpTnlp> nlp;
  bool initialized = false;
  Eigen::VectorXi gauss_newton_rows, gauss_newton_cols;  // the residual pattern gauss_newton was built from
  Eigen::VectorXd gradient, jacobian_values, stationarity;  // fixed variables' multipliers (below)
};

namespace {
// Ipopt 3.11 removes fixed variables (x_lower == x_upper, fixed_variable_treatment make_parameter) and
// returns z = 0 for them, so the stationarity of the result fails there whenever a row or the cost
// depends on one (the centroidal MPC's forces of a swinging foot). A fixed variable's bound takes
// any multiplier: y_x(j) = -(grad f + J'y_g)_j is exact and is what Ipopt would report with duals.
bool fillFixedVariableMultipliers(NlpProblem& problem, const NlpStructure& s, Eigen::VectorXd& gradient,
                                  Eigen::VectorXd& jacobian_values, Eigen::VectorXd& stationarity, NlpResult& r) {
  bool any = false;
  for (int j = 0; j < s.n() && !any; ++j) any = s.x_lower(j) == s.x_upper(j);
  if (!any) return true;
  gradient.resize(s.n());
  jacobian_values.resize(s.dimensions.jacobian_nonzeros);
  if (!problem.costGradient(r.x, gradient) || !problem.jacobianValues(r.x, jacobian_values)) return false;
  stationarity = gradient;
  for (int k = 0; k < s.dimensions.jacobian_nonzeros; ++k)
    stationarity(s.jacobian_cols(k)) += jacobian_values(k) * r.y_g(s.jacobian_rows(k));
  for (int j = 0; j < s.n(); ++j)
    if (s.x_lower(j) == s.x_upper(j)) r.y_x(j) = -stationarity(j);
  return true;
}
}  // namespace

IpoptNlpSolver::IpoptNlpSolver(const Options& options) : options_(options), impl_(std::make_unique<Impl>()) {
  common_ = nlpCommonOptionsOf(options_);
  impl_->app = IpoptApplicationFactory();
  impl_->nlp = new NlpTnlp();
  auto& opt = *impl_->app->Options();
  opt.SetIntegerValue("print_level", options_.print_level);
  opt.SetStringValue("sb", "yes");
  opt.SetNumericValue("tol", options_.tol);
  opt.SetNumericValue("constr_viol_tol", options_.constraint_violation_tolerance);
  opt.SetNumericValue("bound_relax_factor", options_.bound_relax_factor);
  opt.SetIntegerValue("max_iter", options_.max_iterations);
  opt.SetStringValue("linear_solver", options_.linear_solver);
  opt.SetStringValue("mu_strategy", options_.mu_strategy);
  if (std::isfinite(options_.time_limit_s)) opt.SetNumericValue("max_cpu_time", options_.time_limit_s);
  impl_->initialized = impl_->app->Initialize() == Ipopt::Solve_Succeeded;
}

IpoptNlpSolver::IpoptNlpSolver() : IpoptNlpSolver(Options{}) {}

IpoptNlpSolver::~IpoptNlpSolver() = default;

std::string IpoptNlpSolver::libraryVersion() const { return std::string("Ipopt ") + IPOPT_VERSION; }

void IpoptNlpSolver::solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& r) {
  if (!impl_->initialized) {
    r.status = NlpStatus::NumericalFailure;
    r.message = "ipopt: IpoptApplication::Initialize failed";
    return;
  }
  NlpTnlp& nlp = *impl_->nlp;
  nlp.problem = &problem;
  nlp.s = &s;
  nlp.hessian = NlpTnlp::Hessian::LimitedMemory;
  if (options_.hessian == "auto" && s.hasExactHessian()) nlp.hessian = NlpTnlp::Hessian::Exact;
  else if (options_.hessian == "auto" && s.hasGaussNewton()) nlp.hessian = NlpTnlp::Hessian::GaussNewton;
  if (nlp.hessian == NlpTnlp::Hessian::GaussNewton &&
      !(impl_->gauss_newton_rows.size() == s.residual_rows.size() && impl_->gauss_newton_rows == s.residual_rows &&
        impl_->gauss_newton_cols == s.residual_cols)) {
    nlp.gauss_newton.build(s);
    impl_->gauss_newton_rows = s.residual_rows;
    impl_->gauss_newton_cols = s.residual_cols;
  }
  nlp.residual_values.resize(s.dimensions.residual_jacobian_nonzeros);
  nlp.x.resize(s.n());
  nlp.lambda.resize(s.m());
  nlp.x0 = &r.x;
  nlp.y_g0 = &r.y_g;
  nlp.y_x0 = &r.y_x;
  nlp.finalized = false;
  nlp.status = Ipopt::INTERNAL_ERROR;
  auto& opt = *impl_->app->Options();
  opt.SetStringValue("hessian_approximation",
                     nlp.hessian == NlpTnlp::Hessian::LimitedMemory ? "limited-memory" : "exact");
  opt.SetStringValue("warm_start_init_point", options_.warm_start && multipliers_given ? "yes" : "no");
  const Ipopt::ApplicationReturnStatus app_status = impl_->app->OptimizeTNLP(impl_->nlp);
  nlp.problem = nullptr;
  bool evaluated = true;
  if (nlp.finalized && nlp.x_out.size() == s.n()) {
    r.x = nlp.x_out;
    r.y_g = nlp.lambda_out;
    r.y_x = nlp.z_u - nlp.z_l;
    evaluated = fillFixedVariableMultipliers(problem, s, impl_->gradient, impl_->jacobian_values, impl_->stationarity, r);
  }
  r.iterations = nlp.iterations;
  const qp::IpoptRun run = qp::ipoptOutcome(nlp.status, app_status);
  // Diverging iterates: no NLP status of their own (the cost may be unbounded below).
  constexpr NlpStatus kStatus[] = {NlpStatus::Solved,     NlpStatus::MaxIterations,    NlpStatus::TimeLimit,
                                   NlpStatus::Infeasible, NlpStatus::NumericalFailure, NlpStatus::NumericalFailure};
  r.status = kStatus[static_cast<int>(run.outcome)];
  r.message = run.message;
  if (!evaluated) {
    r.status = NlpStatus::NumericalFailure;
    r.message = "ipopt: the problem could not evaluate its gradient or Jacobian at the solution";
  }
}

}  // namespace telewalk::nlp
