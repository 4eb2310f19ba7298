#include "solvers/nlp/nlopt_nlp_solver.hpp"

#include "solvers/multiplier_estimate.hpp"
#include "solvers/nlopt_run.hpp"
#include "solvers/nlopt_solver.hpp"


#include <cmath>
#include <stdexcept>
#include <vector>

namespace telewalk::nlp {

namespace {

struct RowSide {
  int row;
  double sign;  // c = sign * (g_row(x) - bound) <= 0
  double bound;
};

struct Callbacks {
  NlpProblem* problem;
  const NlpStructure* s;
  std::vector<int> eq_rows;
  std::vector<RowSide> ineq;
  Eigen::VectorXd x, g, jacobian_values;
  Eigen::MatrixXd jacobian;  // dense m x n

  void at(const double* xv) { x = Eigen::Map<const Eigen::VectorXd>(xv, s->n()); }
  void evaluate(bool with_jacobian) {
    if (!problem->constraints(x, g) || !g.allFinite()) throw std::runtime_error("constraint evaluation failed");
    if (!with_jacobian) return;
    if (!problem->jacobianValues(x, jacobian_values) || !jacobian_values.allFinite())
      throw std::runtime_error("Jacobian evaluation failed");
    jacobian.setZero();
    for (Eigen::Index k = 0; k < jacobian_values.size(); ++k)
      jacobian(s->jacobian_rows(k), s->jacobian_cols(k)) = jacobian_values(k);
  }
};

double objective(unsigned n, const double* xv, double* grad, void* data) {
  auto* c = static_cast<Callbacks*>(data);
  c->at(xv);
  double f = 0.0;
  if (!c->problem->cost(c->x, f) || !std::isfinite(f)) throw std::runtime_error("cost evaluation failed");
  if (grad != nullptr && !c->problem->costGradient(c->x, Eigen::Map<Eigen::VectorXd>(grad, n)))
    throw std::runtime_error("gradient evaluation failed");
  return f;
}

// Row-major gradients: grad[k * n + j] = d c_k / d x_j.
void equalities(unsigned count, double* result, unsigned n, const double* xv, double* grad, void* data) {
  auto* c = static_cast<Callbacks*>(data);
  c->at(xv);
  c->evaluate(grad != nullptr);
  for (unsigned k = 0; k < count; ++k) {
    const int i = c->eq_rows[k];
    result[k] = c->g(i) - c->s->g_lower(i);
    if (grad != nullptr)
      for (unsigned j = 0; j < n; ++j) grad[k * n + j] = c->jacobian(i, j);
  }
}

void inequalities(unsigned count, double* result, unsigned n, const double* xv, double* grad, void* data) {
  auto* c = static_cast<Callbacks*>(data);
  c->at(xv);
  c->evaluate(grad != nullptr);
  for (unsigned k = 0; k < count; ++k) {
    const RowSide& side = c->ineq[k];
    result[k] = side.sign * (c->g(side.row) - side.bound);
    if (grad != nullptr)
      for (unsigned j = 0; j < n; ++j) grad[k * n + j] = side.sign * c->jacobian(side.row, j);
  }
}

}  // namespace

std::optional<NloptSlsqpNlpSolver::Options> NloptSlsqpNlpSolver::Options::fromSettings(const SolverSettings& settings,
                                                                                      std::string* error) {
  Options o;
  SettingsReader reader(settings, "nlopt-slsqp");
  readNlpCommonOptions(reader, o);
  reader.read("ftol_rel", o.ftol_rel, 0.0, 1.0);
  reader.read("xtol_rel", o.xtol_rel, 0.0, 1.0);
  reader.read("constraint_tolerance", o.constraint_tolerance, 0.0, 1.0);
  reader.read("active_tolerance", o.active_tolerance, 0.0, 1.0);
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

NloptSlsqpNlpSolver::NloptSlsqpNlpSolver(const Options& options) : options_(options) {
  common_ = nlpCommonOptionsOf(options_);
}

NloptSlsqpNlpSolver::NloptSlsqpNlpSolver() : NloptSlsqpNlpSolver(Options{}) {}

std::string NloptSlsqpNlpSolver::libraryVersion() const { return qp::nloptLibraryVersion(); }

void NloptSlsqpNlpSolver::solveImpl(NlpProblem& problem, const NlpStructure& s, bool, NlpResult& r) {
  const int n = s.n(), m = s.m();
  Callbacks c{&problem, &s, {}, {}, Eigen::VectorXd(n), Eigen::VectorXd(m),
              Eigen::VectorXd(s.dimensions.jacobian_nonzeros), Eigen::MatrixXd::Zero(m, n)};
  for (int i = 0; i < m; ++i) {
    if (s.g_lower(i) == s.g_upper(i)) {
      c.eq_rows.push_back(i);
      continue;
    }
    if (!isInfiniteBound(s.g_lower(i))) c.ineq.push_back({i, -1.0, s.g_lower(i)});
    if (!isInfiniteBound(s.g_upper(i))) c.ineq.push_back({i, 1.0, s.g_upper(i)});
  }
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  std::vector<double> lb(static_cast<std::size_t>(n)), ub(static_cast<std::size_t>(n)), x(r.x.data(), r.x.data() + n);
  for (int j = 0; j < n; ++j) {
    lb[static_cast<std::size_t>(j)] = isInfiniteBound(s.x_lower(j)) ? -HUGE_VAL : s.x_lower(j);
    ub[static_cast<std::size_t>(j)] = isInfiniteBound(s.x_upper(j)) ? HUGE_VAL : s.x_upper(j);
  }
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  opt.set_min_objective(objective, &c);
  if (!c.eq_rows.empty())
    opt.add_equality_mconstraint(equalities, &c, std::vector<double>(c.eq_rows.size(), options_.constraint_tolerance));
  if (!c.ineq.empty())
    opt.add_inequality_mconstraint(inequalities, &c, std::vector<double>(c.ineq.size(), options_.constraint_tolerance));
  double f = 0.0;
  const qp::NloptRun run = qp::runNlopt(opt, x, f, options_.ftol_rel, options_.xtol_rel, options_.max_iterations,
                                        options_.time_limit_s);
  r.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  r.iterations = opt.get_numevals();

  // Multipliers from the linearisation at x: the QP with H = 0, g = grad f, A = J and rows
  // lbA <= J x <= ubA shifted so that J x sits where g(x) sits relative to g's bounds.
  qp::QpProblem linear(n, m);
  c.x = r.x;
  bool evaluated = problem.costGradient(c.x, linear.g) && linear.g.allFinite();
  if (evaluated) {
    try {
      c.evaluate(true);
    } catch (const std::exception&) {
      evaluated = false;
    }
  }
  if (evaluated) {
    linear.A = c.jacobian;
    const Eigen::VectorXd shift = linear.A * r.x - c.g;
    linear.lbA = s.g_lower + shift;
    linear.ubA = s.g_upper + shift;
    linear.lb = s.x_lower;
    linear.ub = s.x_upper;
    qp::estimateMultipliers(linear, r.x, options_.active_tolerance, r.y_g, r.y_x);
  }
  constexpr NlpStatus kStatus[] = {NlpStatus::Solved, NlpStatus::MaxIterations, NlpStatus::TimeLimit,
                                   NlpStatus::NumericalFailure};
  r.status = kStatus[static_cast<int>(run.outcome)];
  r.message = run.message;
}

}  // namespace telewalk::nlp
