#include "solvers/nlp/sqp_solver.hpp"

#include "solvers/registry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace telewalk::nlp {

namespace {

constexpr std::string_view kQpPrefix = "qp.";

bool finite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

std::optional<SqpSolver::Options> SqpSolver::Options::fromSettings(const SolverSettings& settings, std::string* error) {
  Options o;
  SolverSettings own;
  for (const auto& [key, value] : settings) {
    if (key.size() > kQpPrefix.size() && key.compare(0, kQpPrefix.size(), kQpPrefix) == 0)
      o.qp_settings.emplace(key.substr(kQpPrefix.size()), value);
    else
      own.emplace(key, value);
  }
  SettingsReader reader(own, "sqp");
  readNlpCommonOptions(reader, o);
  reader.read("qp_solver", o.qp_solver, qp::registeredSolvers());
  reader.read("hessian", o.hessian, {"auto", "exact", "gauss-newton", "bfgs"});
  reader.read("real_time_iterations", o.real_time_iterations, 0, 1000);
  reader.read("hessian_regularization", o.hessian_regularization, 1e-14, 1.0);
  reader.read("armijo", o.armijo, 1e-8, 0.5);
  reader.read("backtracking", o.backtracking, 0.01, 0.99);
  reader.read("max_line_search_steps", o.max_line_search_steps, 1, 200);
  reader.read("second_order_correction", o.second_order_correction);
  reader.read("warm_start", o.warm_start);
  reader.read("record_qp_capacity", o.record_qp_capacity, 0, 10'000'000);
  reader.read("verbose", o.verbose);
  if (!reader.finish(error)) return std::nullopt;
  try {
    (void)qp::makeSolver(o.qp_solver, o.qp_settings);
  } catch (const std::invalid_argument& e) {
    if (error != nullptr) *error = std::string("sqp: qp.* settings: ") + e.what();
    return std::nullopt;
  }
  return o;
}

SqpSolver::SqpSolver(const Options& options) : options_(options), qp_(qp::makeSolver(options.qp_solver, options.qp_settings)) {
  common_ = nlpCommonOptionsOf(options_);
}

SqpSolver::SqpSolver() : SqpSolver(Options{}) {}

SqpSolver::~SqpSolver() = default;

std::string SqpSolver::libraryVersion() const { return "telewalk sqp (QP: " + qp_->libraryVersion() + ")"; }

void SqpSolver::resetWarmStart() {
  qp_->resetWarmStart();
  bfgs_valid_ = false;
}

void SqpSolver::resize(const NlpStructure& s) {
  const int n = s.n(), m = s.m();
  n_ = n;
  m_ = m;
  qp_problem_.resize(n, m);
  qp_->reserve(n, m);
  if (options_.record_qp_capacity > 0 && !recorder_)
    recorder_ = std::make_unique<qp::QpRecorder>(static_cast<std::size_t>(options_.record_qp_capacity), n, m);
  // Sized by a factorization, not by LLT(n): that constructor leaves its info flag unset, and the move
  // assignment then reads it (UBSan: "not a valid value for type ComputationInfo").
  llt_.compute(Eigen::MatrixXd::Identity(n, n));
  bfgs_.setIdentity(n, n);
  bfgs_valid_ = false;
  rho_hint_ = 0.0;
  gradient_.setZero(n);
  g_.setZero(m);
  jacobian_values_.setZero(s.dimensions.jacobian_nonzeros);
  hessian_values_.setZero(s.hasExactHessian() ? s.dimensions.hessian_nonzeros : 0);
  residual_values_.setZero(s.dimensions.residual_jacobian_nonzeros);
  if (s.hasGaussNewton()) gauss_newton_.build(s);
  gauss_newton_values_.setZero(s.hasGaussNewton() ? gauss_newton_.nonzeros() : 0);
  d_.setZero(n);
  x_trial_.setZero(n);
  g_trial_.setZero(m);
  y_g_step_.setZero(m);
  y_x_step_.setZero(n);
  jd_.setZero(m);
  jty_.setZero(n);
  x_old_.setZero(n);
  gradient_old_.setZero(n);
  jacobian_values_old_.setZero(s.dimensions.jacobian_nonzeros);
  bfgs_s_.setZero(n);
  bfgs_y_.setZero(n);
  bfgs_bs_.setZero(n);
  row_side_.assign(static_cast<std::size_t>(m), 0);
  bound_side_.assign(static_cast<std::size_t>(n), 0);
  row_weight_.setZero(m);
  bound_weight_.setZero(n);
  constraint_jtj_.build(n, m, s.jacobian_rows, s.jacobian_cols);
  jtj_values_.setZero(constraint_jtj_.nonzeros());
  jtj_written_ = false;
  cached_.jacobian_rows = s.jacobian_rows;
  cached_.jacobian_cols = s.jacobian_cols;
  cached_.hessian_rows = s.hessian_rows;
  cached_.hessian_cols = s.hessian_cols;
  cached_.residual_rows = s.residual_rows;
  cached_.residual_cols = s.residual_cols;
}

bool SqpSolver::evaluateDerivatives(NlpProblem& problem, const Eigen::VectorXd& x) {
  return problem.costGradient(x, gradient_) && problem.jacobianValues(x, jacobian_values_) && finite(gradient_) &&
         finite(jacobian_values_);
}

void SqpSolver::scatterJacobian(const NlpStructure& s) {
  // Entries outside the pattern stay at the zero resize() wrote.
  for (Eigen::Index k = 0; k < jacobian_values_.size(); ++k)
    qp_problem_.A(s.jacobian_rows(k), s.jacobian_cols(k)) = jacobian_values_(k);
}

bool SqpSolver::buildHessian(NlpProblem& problem, const NlpStructure& s, const Eigen::VectorXd& x,
                             const Eigen::VectorXd& y_g) {
  Eigen::MatrixXd& H = qp_problem_.H;
  H.diagonal().setZero();
  if (jtj_written_) {
    // An earlier augmentation wrote outside the Hessian's pattern: clear it.
    jtj_written_ = false;
    for (int k = 0; k < constraint_jtj_.nonzeros(); ++k) {
      const int r = constraint_jtj_.rows()[static_cast<std::size_t>(k)];
      const int c = constraint_jtj_.cols()[static_cast<std::size_t>(k)];
      H(r, c) = H(c, r) = 0.0;
    }
  }
  switch (hessian_) {
    case Hessian::Exact:
      if (!problem.hessianValues(x, 1.0, y_g, hessian_values_) || !finite(hessian_values_)) return false;
      for (Eigen::Index k = 0; k < hessian_values_.size(); ++k) {
        H(s.hessian_rows(k), s.hessian_cols(k)) = hessian_values_(k);
        H(s.hessian_cols(k), s.hessian_rows(k)) = hessian_values_(k);
      }
      break;
    case Hessian::GaussNewton:
      if (!problem.residualJacobianValues(x, residual_values_) || !finite(residual_values_)) return false;
      gauss_newton_.values(residual_values_, 1.0, gauss_newton_values_);
      for (int k = 0; k < gauss_newton_.nonzeros(); ++k) {
        const int r = gauss_newton_.rows()[static_cast<std::size_t>(k)];
        const int c = gauss_newton_.cols()[static_cast<std::size_t>(k)];
        H(r, c) = H(c, r) = gauss_newton_values_(k);
      }
      break;
    case Hessian::Bfgs:
      H = bfgs_;
      break;
  }
  double delta = options_.hessian_regularization * std::max(1.0, H.diagonal().cwiseAbs().maxCoeff());
  H.diagonal().array() += delta;
  last_delta_ = delta;
  rho_ = 0.0;
  if (hessian_ != Hessian::Exact) return true;  // positive semidefinite by construction
  if (rho_hint_ == 0.0) {  // the last Hessian needed no augmentation: try H alone first
    llt_.compute(H);
    if (llt_.info() == Eigen::Success) return true;
  }
  // Indefinite. First H + rho (J_A'J_A + I_B) over the predicted active rows A (equalities, and the
  // inequalities whose multiplier is nonzero) and active bounds B: on the QP's face of those
  // constraints it differs from H by a constant (the linear term is corrected in augmentationShift),
  // so when the prediction holds the step and the multipliers are those of H itself, and for rho
  // large enough it is positive definite whenever H is on that face's null space (second-order
  // sufficiency at a solution; the MPC's dynamics rows carry the curvature).
  if (num_active_ > 0) {
    constraint_jtj_.values(jacobian_values_, 1.0, jtj_values_, &row_weight_);
    double scale = bound_weight_.maxCoeff();
    for (int k = 0; k < constraint_jtj_.nonzeros(); ++k)
      if (constraint_jtj_.rows()[static_cast<std::size_t>(k)] == constraint_jtj_.cols()[static_cast<std::size_t>(k)])
        scale = std::max(scale, jtj_values_(k));
    if (scale > 0.0) {
      // From the last rho that worked (one Cholesky in the usual case), else from the scale ratio.
      double step = rho_hint_ > 0.0 ? rho_hint_ : std::max(1.0, H.diagonal().cwiseAbs().maxCoeff()) / scale;
      const auto add = [&](double w) {
        jtj_written_ = true;
        for (int k = 0; k < constraint_jtj_.nonzeros(); ++k) {
          const int r = constraint_jtj_.rows()[static_cast<std::size_t>(k)];
          const int c = constraint_jtj_.cols()[static_cast<std::size_t>(k)];
          H(r, c) += w * jtj_values_(k);
          if (r != c) H(c, r) += w * jtj_values_(k);
        }
        H.diagonal() += w * bound_weight_;
      };
      for (int attempt = 0; attempt < 6; ++attempt) {
        add(step);
        rho_ += step;
        step = 9.0 * rho_;  // rho grows tenfold per attempt
        llt_.compute(H);
        if (llt_.info() == Eigen::Success) {
          rho_hint_ = rho_;
          return true;
        }
      }
      // Negative curvature on that face too (far from a solution): back to H, then delta.
      add(-rho_);
      rho_ = 0.0;
      rho_hint_ = 0.0;
    }
  }
  // Still indefinite: grow delta tenfold until the Cholesky succeeds.
  for (int attempt = 0; attempt < 40; ++attempt) {
    llt_.compute(H);
    if (llt_.info() == Eigen::Success) return true;
    H.diagonal().array() += 9.0 * delta;
    delta *= 10.0;
    last_delta_ = delta;
  }
  return false;
}

// The active set the next QP is expected to have (side +1 upper, -1 lower, 2 equality): equality
// rows and fixed variables, and the rows and bounds with a nonzero multiplier that hold with equality
// at x now. Only those: the augmentation of a constraint that is not active at x would move the
// QP's stationary point off the NLP's (a wrong prediction must cost speed, not correctness).
void SqpSolver::predictActiveSet(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g,
                                 const Eigen::VectorXd& y_x) {
  const auto side = [](double value, double lower, double upper, double y) -> signed char {
    if (lower == upper) return 2;
    const auto at = [value](double bound) { return std::abs(value - bound) <= 1e-9 * std::max(1.0, std::abs(bound)); };
    if (y > 0.0 && !isInfiniteBound(upper) && at(upper)) return 1;
    if (y < 0.0 && !isInfiniteBound(lower) && at(lower)) return -1;
    return 0;
  };
  num_active_ = 0;
  for (int i = 0; i < s.m(); ++i) {
    row_side_[static_cast<std::size_t>(i)] = side(g_(i), s.g_lower(i), s.g_upper(i), y_g(i));
    row_weight_(i) = row_side_[static_cast<std::size_t>(i)] != 0 ? 1.0 : 0.0;
    num_active_ += row_side_[static_cast<std::size_t>(i)] != 0 ? 1 : 0;
  }
  for (int j = 0; j < s.n(); ++j) {
    bound_side_[static_cast<std::size_t>(j)] = side(x(j), s.x_lower(j), s.x_upper(j), y_x(j));
    bound_weight_(j) = bound_side_[static_cast<std::size_t>(j)] != 0 ? 1.0 : 0.0;
    num_active_ += bound_side_[static_cast<std::size_t>(j)] != 0 ? 1 : 0;
  }
}

// The QP's linear term for H + rho (J_A'J_A + I_B): grad f - rho (J_A' b_A + b_B) with b the active
// side's bound in the QP, so that the minimiser on that face is the one of H (see buildHessian).
void SqpSolver::augmentationShift(const NlpStructure& s) {
  qp_problem_.g = gradient_;
  if (rho_ == 0.0) return;
  jty_.setZero();
  for (Eigen::Index k = 0; k < jacobian_values_.size(); ++k) {
    const int row = s.jacobian_rows(k);
    const signed char side = row_side_[static_cast<std::size_t>(row)];
    if (side != 0) jty_(s.jacobian_cols(k)) += jacobian_values_(k) * (side == 1 ? qp_problem_.ubA(row) : qp_problem_.lbA(row));
  }
  for (int j = 0; j < s.n(); ++j) {
    const signed char side = bound_side_[static_cast<std::size_t>(j)];
    if (side != 0) jty_(j) += side == 1 ? qp_problem_.ub(j) : qp_problem_.lb(j);
  }
  qp_problem_.g.noalias() -= rho_ * jty_;
}

double SqpSolver::violationL1(const NlpStructure& s, const Eigen::VectorXd& g) const {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (!isInfiniteBound(s.g_lower(i)) && g(i) < s.g_lower(i)) sum += s.g_lower(i) - g(i);
    if (!isInfiniteBound(s.g_upper(i)) && g(i) > s.g_upper(i)) sum += g(i) - s.g_upper(i);
  }
  return sum;
}

// Damped BFGS (Powell): s = x - x_old, y = grad L(x) - grad L(x_old) at the new multipliers; when
// s'y < 0.2 s'Bs, y is blended with Bs so that the update keeps B positive definite.
void SqpSolver::updateBfgs(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g) {
  bfgs_s_ = x - x_old_;
  bfgs_y_ = gradient_ - gradient_old_;
  for (Eigen::Index k = 0; k < jacobian_values_.size(); ++k)
    bfgs_y_(s.jacobian_cols(k)) += (jacobian_values_(k) - jacobian_values_old_(k)) * y_g(s.jacobian_rows(k));
  double sy = bfgs_s_.dot(bfgs_y_);
  if (!bfgs_valid_ && sy > 0.0) {
    bfgs_.setIdentity();
    bfgs_ *= bfgs_y_.squaredNorm() / sy;  // the usual scaling of the first matrix
    bfgs_valid_ = true;
  }
  bfgs_bs_.noalias() = bfgs_ * bfgs_s_;
  const double sbs = bfgs_s_.dot(bfgs_bs_);
  if (!(sbs > 1e-300) || !std::isfinite(sy)) return;
  if (sy < 0.2 * sbs) {
    const double theta = 0.8 * sbs / (sbs - sy);
    bfgs_y_ = theta * bfgs_y_ + (1.0 - theta) * bfgs_bs_;
    sy = bfgs_s_.dot(bfgs_y_);
  }
  if (!(sy > 0.0)) return;
  for (Eigen::Index j = 0; j < bfgs_.cols(); ++j)
    bfgs_.col(j) += (bfgs_y_(j) / sy) * bfgs_y_ - (bfgs_bs_(j) / sbs) * bfgs_bs_;
}

std::size_t SqpSolver::writeRecordedQps(const std::string& dir) const {
  if (!recorder_) return 0;
  recorder_->write(dir, "sqp/" + std::string(qp_->name()));
  return recorder_->size();
}

void SqpSolver::solveImpl(NlpProblem& problem, const NlpStructure& s, bool multipliers_given, NlpResult& r) {
  (void)multipliers_given;  // the caller's multipliers are in r.y_g / r.y_x (zero when not given)
  const auto start = std::chrono::steady_clock::now();
  ++solve_count_;
  const int n = s.n();
  Hessian wanted = Hessian::Bfgs;
  if (options_.hessian == "exact" || (options_.hessian == "auto" && s.hasExactHessian())) wanted = Hessian::Exact;
  else if (options_.hessian == "gauss-newton" || (options_.hessian == "auto" && s.hasGaussNewton()))
    wanted = Hessian::GaussNewton;
  if ((wanted == Hessian::Exact && !s.hasExactHessian()) || (wanted == Hessian::GaussNewton && !s.hasGaussNewton())) {
    r.status = NlpStatus::InvalidInput;
    r.message = wanted == Hessian::Exact ? "sqp: hessian = \"exact\" but the problem gives no Hessian"
                                         : "sqp: hessian = \"gauss-newton\" but the problem gives no residuals";
    return;
  }
  // The buffers, the zeros of A and H outside the patterns and the J'J patterns belong to one
  // structure: another problem (other patterns at the same sizes) resizes. Comparing costs O(nnz).
  const auto same = [](const Eigen::VectorXi& a, const Eigen::VectorXi& b) { return a.size() == b.size() && a == b; };
  const bool same_structure = n == n_ && s.m() == m_ && same(cached_.jacobian_rows, s.jacobian_rows) &&
                              same(cached_.jacobian_cols, s.jacobian_cols) &&
                              same(cached_.hessian_rows, s.hessian_rows) && same(cached_.hessian_cols, s.hessian_cols) &&
                              same(cached_.residual_rows, s.residual_rows) && same(cached_.residual_cols, s.residual_cols);
  if (!same_structure || wanted != hessian_) {
    hessian_ = wanted;
    resize(s);
  }
  if (!options_.warm_start) resetWarmStart();

  Eigen::VectorXd& x = r.x;
  Eigen::VectorXd& y_g = r.y_g;
  Eigen::VectorXd& y_x = r.y_x;
  double f = 0.0;
  int qp_iterations = 0;
  r.qp_iterations = 0;
  const auto fail = [&](NlpStatus status, const char* what, int iteration) {
    char buffer[256];
    std::snprintf(buffer, sizeof(buffer), "sqp: %s (iteration %d)", what, iteration);
    r.status = status;
    r.message = buffer;
  };
  if (!problem.cost(x, f) || !problem.constraints(x, g_) || !std::isfinite(f) || !finite(g_) ||
      !evaluateDerivatives(problem, x)) {
    fail(NlpStatus::NumericalFailure, "evaluation failed at the initial point", 0);
    r.iterations = 0;
    return;
  }
  const int limit = options_.real_time_iterations > 0 ? options_.real_time_iterations : options_.max_iterations;
  double mu = 0.0;  // l1 penalty of the merit, non-decreasing within a solve
  int tiny_steps = 0;
  int k = 0;
  NlpResiduals absolute, relative;
  for (;; ++k) {
    residualsFromValues(s, x, y_g, y_x, f, gradient_, g_, jacobian_values_, jty_, absolute, relative);
    if (residualsPass(relative, options_.tolerance, options_.constraint_violation_tolerance)) {
      r.status = NlpStatus::Solved;
      r.message = "sqp: converged";
      break;
    }
    if (k >= limit) {
      if (options_.real_time_iterations > 0) fail(NlpStatus::RealTimeIteration, "real-time iterations done", k);
      else fail(NlpStatus::MaxIterations, "max_iterations reached", k);
      break;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > options_.time_limit_s) {
      fail(NlpStatus::TimeLimit, "time_limit_s reached", k);
      break;
    }
    if (hessian_ == Hessian::Exact) predictActiveSet(s, x, y_g, y_x);
    if (!buildHessian(problem, s, x, y_g)) {
      fail(NlpStatus::NumericalFailure, "Hessian evaluation failed or could not be made positive definite", k);
      break;
    }
    scatterJacobian(s);
    qp_problem_.lbA = s.g_lower - g_;
    qp_problem_.ubA = s.g_upper - g_;
    qp_problem_.lb = s.x_lower - x;
    qp_problem_.ub = s.x_upper - x;
    augmentationShift(s);
    // Unknown, not Changed: the backend compares (n^2 + nm, cheap beside a factorization) and keeps its
    // factorization when B is bit-identical (Gauss-Newton with linear residuals) and the rows of J
    // that did not change (linear rows).
    const qp::QpResult& q = qp_->solve(qp_problem_);
    if (recorder_) recorder_->record(static_cast<double>(solve_count_), qp_problem_, q);
    const int step_qp_iterations = q.iterations;  // q is the backend's result object: the correction reuses it
    qp_iterations += std::max(step_qp_iterations, 0);
    if (q.status == qp::QpStatus::Infeasible) {
      fail(NlpStatus::Infeasible, "the linearised constraints are inconsistent", k);
      break;
    }
    if (q.status != qp::QpStatus::Solved) {
      char buffer[256];
      std::snprintf(buffer, sizeof(buffer), "sqp: QP subproblem %.*s at iteration %d: %s",
                    static_cast<int>(toString(q.status).size()), toString(q.status).data(), k, q.message.c_str());
      r.status = NlpStatus::NumericalFailure;
      r.message = buffer;
      break;
    }
    d_ = q.x;
    y_g_step_ = q.y_A;
    y_x_step_ = q.y_bounds;
    if (d_.lpNorm<Eigen::Infinity>() <= 1e-14 * (1.0 + x.lpNorm<Eigen::Infinity>())) {
      // x is a KKT point of the QP: its multipliers are the NLP's at x.
      y_g = y_g_step_;
      y_x = y_x_step_;
      if (++tiny_steps >= 2) {
        residualsFromValues(s, x, y_g, y_x, f, gradient_, g_, jacobian_values_, jty_, absolute, relative);
        if (residualsPass(relative, options_.tolerance, options_.constraint_violation_tolerance)) {
          r.status = NlpStatus::Solved;
          r.message = "sqp: converged";
        } else {
          fail(NlpStatus::NumericalFailure, "zero step but the residuals do not pass", k);
        }
        break;
      }
      continue;
    }
    tiny_steps = 0;
    mu = std::max(mu, 2.0 * y_g_step_.lpNorm<Eigen::Infinity>() + 1e-8);
    const double merit = f + mu * violationL1(s, g_);
    const double slope = std::min(gradient_.dot(d_) - mu * violationL1(s, g_), 0.0);
    double alpha = 1.0, f_trial = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < options_.max_line_search_steps && !accepted; ++ls, alpha *= options_.backtracking) {
      x_trial_ = (x + alpha * d_).cwiseMax(s.x_lower).cwiseMin(s.x_upper);
      if (!problem.cost(x_trial_, f_trial) || !problem.constraints(x_trial_, g_trial_) || !std::isfinite(f_trial) ||
          !finite(g_trial_))
        continue;  // outside the domain: shorter step
      const double violation_trial = violationL1(s, g_trial_);
      if (f_trial + mu * violation_trial <= merit + options_.armijo * alpha * slope) {
        accepted = true;
        break;
      }
      if (ls == 0 && options_.second_order_correction && violation_trial > 0.0) {
        // Second-order correction: the same QP with the rows' bounds shifted by the constraints'
        // curvature along d (g(x + d) - g(x) - J d), so the corrected step lands nearer g's bounds.
        jd_.noalias() = qp_problem_.A * d_;
        qp_problem_.lbA = s.g_lower - g_trial_ + jd_;
        qp_problem_.ubA = s.g_upper - g_trial_ + jd_;
        augmentationShift(s);
        const qp::QpResult& c = qp_->solve(qp_problem_, {qp::DataChange::Unchanged, qp::DataChange::Unchanged});
        qp_iterations += std::max(c.iterations, 0);
        if (c.status == qp::QpStatus::Solved) {
          x_trial_ = (x + c.x).cwiseMax(s.x_lower).cwiseMin(s.x_upper);
          if (problem.cost(x_trial_, f_trial) && problem.constraints(x_trial_, g_trial_) && std::isfinite(f_trial) &&
              finite(g_trial_) && f_trial + mu * violationL1(s, g_trial_) <= merit + options_.armijo * slope) {
            d_ = c.x;
            accepted = true;
            break;
          }
        }
      }
    }
    if (!accepted) {
      fail(NlpStatus::NumericalFailure, "line search found no decrease of the merit function", k);
      break;
    }
    if (hessian_ == Hessian::Bfgs) {
      x_old_ = x;
      gradient_old_ = gradient_;
      jacobian_values_old_ = jacobian_values_;
    }
    if (options_.verbose)
      std::fprintf(stderr, "sqp %3d: f %.10g |c|_1 %.3g stat %.3g compl %.3g |d| %.3g alpha %.3g mu %.3g delta %.3g rho %.3g qp %d\n", k, f,
                   violationL1(s, g_), relative.stationarity, relative.complementarity, d_.lpNorm<Eigen::Infinity>(),
                   alpha, mu, last_delta_, rho_, step_qp_iterations);
    x = x_trial_;
    f = f_trial;
    g_ = g_trial_;
    y_g += alpha * (y_g_step_ - y_g);
    y_x += alpha * (y_x_step_ - y_x);
    if (!evaluateDerivatives(problem, x)) {
      fail(NlpStatus::NumericalFailure, "derivative evaluation failed", k + 1);
      ++k;
      break;
    }
    if (hessian_ == Hessian::Bfgs) updateBfgs(s, x, y_g);
  }
  r.iterations = k;
  r.qp_iterations = qp_iterations;
}

}  // namespace telewalk::nlp
