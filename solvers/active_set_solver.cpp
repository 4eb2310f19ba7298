#include "solvers/active_set_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace telewalk::qp {

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr double kTinyMultiplierStep = 1e-14;  // r_k > this counts as a positive GI ratio entry

}  // namespace

// ---------------------------------------------------------------------------------------------
// Options

std::optional<ActiveSetSolver::Options> ActiveSetSolver::Options::fromSettings(
    const SolverSettings& settings, std::string* error) {
  Options o;
  SettingsReader reader(settings, "active-set");
  readCommonOptions(reader, o);
  reader.read("feasibility_tolerance", o.feasibility_tolerance, 0.0, 1e-3);
  reader.read("linear_dependence_tolerance", o.linear_dependence_tolerance, 1e-16, 1e-2);
  reader.read("pd_tolerance", o.pd_tolerance, 0.0, 1e-2);
  reader.read("proximal_rho", o.proximal_rho, 1e-12, 1.0);
  reader.read("max_proximal_iterations", o.max_proximal_iterations, 1, 100'000'000);
  reader.read("warm_start", o.warm_start);
  if (!reader.finish(error)) return std::nullopt;
  return o;
}

bool ActiveSetSolver::Options::isValid(std::string* error) const {
  auto fail = [&](const char* what, double value, const char* bound) {
    if (error != nullptr) {
      char buffer[200];
      std::snprintf(buffer, sizeof(buffer), "active-set: %s: expected %s, got %.17g", what, bound, value);
      *error = buffer;
    }
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations", max_iterations, ">= 1");
  if (!(time_limit_s > 0.0)) return fail("time_limit_s", time_limit_s, "> 0");
  if (!(primal_tolerance > 0.0)) return fail("primal_tolerance", primal_tolerance, "> 0");
  if (!(dual_tolerance > 0.0)) return fail("dual_tolerance", dual_tolerance, "> 0");
  if (!(gap_tolerance > 0.0)) return fail("gap_tolerance", gap_tolerance, "> 0");
  if (!(feasibility_tolerance >= 0.0)) return fail("feasibility_tolerance", feasibility_tolerance, ">= 0");
  if (!(linear_dependence_tolerance > 0.0 && linear_dependence_tolerance < 1.0)) {
    return fail("linear_dependence_tolerance", linear_dependence_tolerance, "in (0, 1)");
  }
  if (!(pd_tolerance >= 0.0)) return fail("pd_tolerance", pd_tolerance, ">= 0");
  if (!(proximal_rho > 0.0)) return fail("proximal_rho", proximal_rho, "> 0");
  if (max_proximal_iterations < 1) return fail("max_proximal_iterations", max_proximal_iterations, ">= 1");
  return true;
}

// ---------------------------------------------------------------------------------------------

ActiveSetSolver::ActiveSetSolver(const Options& options) : options_(options) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument(error);
  common_ = commonOptionsOf(options_);
}

ActiveSetSolver::ActiveSetSolver() : ActiveSetSolver(Options{}) {}

ActiveSetSolver::~ActiveSetSolver() = default;

void ActiveSetSolver::reserve(Eigen::Index n, Eigen::Index m) {
  n_ = n;
  m_ = m;
  H_cache_.setZero(n, n);
  L_.setZero(n, n);
  Jinv_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  Jeq_.setZero(n, n);
  Req_.setZero(n, n);
  AT_.setZero(n, m);
  x_.setZero(n);
  u_.setZero(n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  w_.setZero(n);
  v_.setZero(n);
  b_act_.setZero(n);
  g_eff_.setZero(n);
  Ax_.setZero(m);
  rownorm_.setZero(m);
  x_prox_.setZero(n);
  dx_.setZero(n);
  const auto cap = static_cast<std::size_t>(n + m + 1);
  active_.assign(static_cast<std::size_t>(n + 1), -1);
  is_eq_.assign(static_cast<std::size_t>(n + 1), 0);
  eq_ids_.clear();
  eq_ids_.reserve(cap);
  new_eq_ids_.clear();
  new_eq_ids_.reserve(cap);
  dep_eq_ids_.clear();
  dep_eq_ids_.reserve(cap);
  prev_ids_.clear();
  prev_ids_.reserve(cap);
  skipped_.clear();
  skipped_.reserve(static_cast<std::size_t>(2 * (n + m)));
  eq_snapshot_ids_.clear();
  eq_snapshot_ids_.reserve(cap);
  row_changed_.assign(static_cast<std::size_t>(m), 1);
  in_active_.assign(static_cast<std::size_t>(2 * (n + m)), 0);
  zero_row_.assign(static_cast<std::size_t>(m), 0);
  q_ = 0;
  q_eq_ = 0;
  factor_valid_ = false;
  snapshot_valid_ = false;
  state_valid_ = false;
  have_prev_x_ = false;
  prox_mode_ = false;
}

void ActiveSetSolver::resetWarmStart() {
  factor_valid_ = false;
  snapshot_valid_ = false;
  state_valid_ = false;
  have_prev_x_ = false;
  prev_ids_.clear();
  q_ = 0;
}

double ActiveSetSolver::elapsed() const { return nowSeconds() - start_time_; }

// ---------------------------------------------------------------------------------------------
// Factorization of H: L L' = H (or H + rho I), Jinv_ = L^-T (upper triangular).

bool ActiveSetSolver::factorHessian(const QpProblem& p) {
  const Eigen::Index n = n_;
  H_cache_ = p.H;
  double max_diag = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(p.H(i, i)));

  auto cholesky = [&](double shift) {
    L_ = p.H;
    if (shift != 0.0) L_.diagonal().array() += shift;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(L_);  // in place: L_ holds L in its lower triangle
    if (llt.info() != Eigen::Success) return false;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double pivot = L_(j, j) * L_(j, j);
      if (!(pivot > options_.pd_tolerance * max_diag) || !std::isfinite(pivot)) return false;
    }
    return true;
  };

  prox_mode_ = false;
  rho_ = 0.0;
  if (!cholesky(0.0)) {
    prox_mode_ = true;
    rho_ = options_.proximal_rho * max_diag;
    if (!cholesky(rho_)) return false;
  }
  // Jinv_ = L^-T: solve L' X = I (upper triangular result).
  Jinv_.setIdentity();
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(Jinv_);
  factor_valid_ = true;
  snapshot_valid_ = false;
  state_valid_ = false;
  return true;
}

// Copies A' into AT_, records which rows changed bit-wise, row norms and zero rows.
void ActiveSetSolver::prepareRows(const QpProblem& p) {
  const Eigen::Index m = m_;
  const Eigen::Index n = n_;
  double max_norm = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    bool changed = false;
    double sq = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double a = p.A(i, j);
      if (a != AT_(j, i)) {
        changed = true;
        AT_(j, i) = a;
      }
      sq += a * a;
    }
    row_changed_[static_cast<std::size_t>(i)] = changed ? 1 : 0;
    rownorm_(i) = std::sqrt(sq);
    max_norm = std::max(max_norm, rownorm_(i));
  }
  const double zero_level = 1e-14 * std::max(1.0, max_norm);
  for (Eigen::Index i = 0; i < m; ++i) zero_row_[static_cast<std::size_t>(i)] = rownorm_(i) <= zero_level ? 1 : 0;
}

double ActiveSetSolver::rhs(const QpProblem& p, int id) const {
  const auto m2 = static_cast<int>(2 * m_);
  if (id < m2) {
    const int i = id >> 1;
    return (id & 1) ? -p.ubA(i) : p.lbA(i);
  }
  const int j = (id - m2) >> 1;
  return ((id - m2) & 1) ? -p.ub(j) : p.lb(j);
}

double ActiveSetSolver::normalDotX(int id) const {
  const auto m2 = static_cast<int>(2 * m_);
  if (id < m2) return (id & 1) ? -Ax_(id >> 1) : Ax_(id >> 1);
  const int j = (id - m2) >> 1;
  return ((id - m2) & 1) ? -x_(j) : x_(j);
}

void ActiveSetSolver::computeD(int id) {
  const auto m2 = static_cast<int>(2 * m_);
  if (id < m2) {
    d_.noalias() = J_.transpose() * AT_.col(id >> 1);
    if (id & 1) d_ = -d_;
  } else {
    const int j = (id - m2) >> 1;
    if ((id - m2) & 1) {
      d_ = -J_.row(j).transpose();
    } else {
      d_ = J_.row(j).transpose();
    }
  }
}

bool ActiveSetSolver::dependentD() const {
  const Eigen::Index free = n_ - q_;
  if (free <= 0) return true;
  const double full = d_.norm();
  const double part = d_.tail(free).norm();
  return !(part > options_.linear_dependence_tolerance * full);
}

// Adds the constraint whose d_ = J' n was just computed: one Householder reflection on the free
// columns of J maps d2 to alpha e1, then R gets the column [d1; alpha].
void ActiveSetSolver::addConstraint(int id, bool equality, double multiplier) {
  const Eigen::Index n = n_;
  const Eigen::Index q = q_;
  const Eigen::Index k = n - q;
  if (k > 1) {
    auto v = v_.head(k);
    v = d_.tail(k);
    const double sigma = v.norm();
    const double alpha = v(0) > 0.0 ? -sigma : sigma;
    v(0) -= alpha;
    const double vv = v.squaredNorm();
    if (vv > 0.0) {
      auto w = w_.head(n);
      w.noalias() = J_.rightCols(k) * v;
      w *= 2.0 / vv;
      J_.rightCols(k).noalias() -= w * v.transpose();
    }
    R_.col(q).head(q) = d_.head(q);
    R_(q, q) = alpha;
  } else {
    R_.col(q).head(q) = d_.head(q);
    R_(q, q) = d_(q);
  }
  active_[static_cast<std::size_t>(q)] = id;
  in_active_[static_cast<std::size_t>(id)] = 1;
  is_eq_[static_cast<std::size_t>(q)] = equality ? 1 : 0;
  u_(q) = multiplier;
  ++q_;
}

// Removes working-set entry k: shift the columns of R left, then restore the triangle with Givens
// rotations on rows (j, j+1) of R and columns (j, j+1) of J.
void ActiveSetSolver::dropConstraint(int k) {
  const int q = q_;
  in_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = 0;
  for (int j = k; j < q - 1; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    active_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j + 1)];
    is_eq_[static_cast<std::size_t>(j)] = is_eq_[static_cast<std::size_t>(j + 1)];
    u_(j) = u_(j + 1);
  }
  q_ = q - 1;
  const int qn = q_;
  for (int j = k; j < qn; ++j) {
    const double a = R_(j, j);
    const double b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::hypot(a, b);
    const double c = a / h;
    const double s = b / h;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int col = j + 1; col < qn; ++col) {
      const double t1 = R_(j, col);
      const double t2 = R_(j + 1, col);
      R_(j, col) = c * t1 + s * t2;
      R_(j + 1, col) = -s * t1 + c * t2;
    }
    auto cj = J_.col(j);
    auto cj1 = J_.col(j + 1);
    for (Eigen::Index i = 0; i < n_; ++i) {
      const double t1 = cj(i);
      const double t2 = cj1(i);
      cj(i) = c * t1 + s * t2;
      cj1(i) = -s * t1 + c * t2;
    }
  }
}

// z_ = J2 d2 (primal step direction), r_ = R^-1 d1 (change of the active multipliers).
void ActiveSetSolver::computeStep() {
  const Eigen::Index q = q_;
  const Eigen::Index k = n_ - q;
  if (k > 0) {
    z_.noalias() = J_.rightCols(k) * d_.tail(k);
  } else {
    z_.setZero();
  }
  if (q > 0) {
    r_.head(q) = d_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  }
}

// The minimizer on the working set {n_k' x = b_k}: with y1 = R^-T b,
// x = J1 y1 - J2 J2' g, u = R^-1 (y1 + J1' g).
void ActiveSetSolver::computeSubspacePoint(const QpProblem& p) {
  const Eigen::Index q = q_;
  const Eigen::Index k = n_ - q;
  if (k > 0) {
    auto w = w_.head(k);
    w.noalias() = J_.rightCols(k).transpose() * g_eff_;
    w = -w;
    x_.noalias() = J_.rightCols(k) * w;
  } else {
    x_.setZero();
  }
  if (q > 0) {
    auto b = b_act_.head(q);
    for (Eigen::Index i = 0; i < q; ++i) b(i) = rhs(p, active_[static_cast<std::size_t>(i)]);
    R_.topLeftCorner(q, q).transpose().triangularView<Eigen::Lower>().solveInPlace(b);
    x_.noalias() += J_.leftCols(q) * b;
    auto u = u_.head(q);
    u = b;
    u.noalias() += J_.leftCols(q).transpose() * g_eff_;
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u);
  }
}

bool ActiveSetSolver::isValidInequality(const QpProblem& p, int id) const {
  const auto m2 = static_cast<int>(2 * m_);
  if (id < 0 || id >= m2 + static_cast<int>(2 * n_)) return false;
  if (id < m2) {
    const int i = id >> 1;
    if (zero_row_[static_cast<std::size_t>(i)] || p.lbA(i) == p.ubA(i)) return false;
    return !isInfiniteBound((id & 1) ? p.ubA(i) : p.lbA(i));
  }
  const int j = (id - m2) >> 1;
  if (p.lb(j) == p.ub(j)) return false;
  return !isInfiniteBound(((id - m2) & 1) ? p.ub(j) : p.lb(j));
}

void ActiveSetSolver::updateAx(const QpProblem&) {
  if (m_ > 0) Ax_.noalias() = AT_.transpose() * x_;
}

// One dual active-set run from the current working set with linear term g_eff_.
QpStatus ActiveSetSolver::runDual(const QpProblem& p, int& iterations, double deadline_s) {
  const Eigen::Index n = n_;
  const Eigen::Index m = m_;
  const auto m2 = static_cast<int>(2 * m);
  const double ftol = options_.feasibility_tolerance;

  for (int id : skipped_) {
    if (in_active_[static_cast<std::size_t>(id)] == 2) in_active_[static_cast<std::size_t>(id)] = 0;
  }
  skipped_.clear();
  computeSubspacePoint(p);
restart:
  // Inequalities with a wrong-sign multiplier leave the working set (most negative first).
  for (;;) {
    int worst = -1;
    double most = 0.0;
    for (int k = 0; k < q_; ++k) {
      if (!is_eq_[static_cast<std::size_t>(k)] && u_(k) < most) {
        most = u_(k);
        worst = k;
      }
    }
    if (worst < 0) break;
    dropConstraint(worst);
    if (++iterations > options_.max_iterations) return QpStatus::IterationLimit;
    computeSubspacePoint(p);
  }
  updateAx(p);
  // Dependent (skipped) equalities must hold at the working-set point.
  for (int id : dep_eq_ids_) {
    const double b = rhs(p, id);
    if (std::abs(normalDotX(id) - b) > options_.primal_tolerance * std::max(1.0, std::abs(b))) {
      return QpStatus::Infeasible;
    }
  }

  for (;;) {
    // Step 1: the most violated constraint (slack scaled by the normal's norm).
    int p_id = -1;
    double worst = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (zero_row_[static_cast<std::size_t>(i)] || p.lbA(i) == p.ubA(i)) continue;
      const double ax = Ax_(i);
      const double lo = p.lbA(i);
      const double hi = p.ubA(i);
      // in_active_: 1 = in the working set, 2 = skipped for this run (see the certificate below).
      const bool act_lo = in_active_[static_cast<std::size_t>(2 * i)] != 0;
      const bool act_hi = in_active_[static_cast<std::size_t>(2 * i + 1)] != 0;
      if (lo > -kInfinity && !act_lo) {
        const double s = ax - lo;
        if (s < -ftol * std::max(1.0, std::abs(lo))) {
          const double score = s / rownorm_(i);
          if (score < worst) { worst = score; p_id = static_cast<int>(2 * i); }
        }
      }
      if (hi < kInfinity && !act_hi) {
        const double s = hi - ax;
        if (s < -ftol * std::max(1.0, std::abs(hi))) {
          const double score = s / rownorm_(i);
          if (score < worst) { worst = score; p_id = static_cast<int>(2 * i + 1); }
        }
      }
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      const double lo = p.lb(j);
      const double hi = p.ub(j);
      if (lo == hi) continue;
      const double xj = x_(j);
      const auto base = static_cast<std::size_t>(m2 + 2 * j);
      if (lo > -kInfinity && !in_active_[base]) {
        const double s = xj - lo;
        if (s < -ftol * std::max(1.0, std::abs(lo)) && s < worst) { worst = s; p_id = m2 + static_cast<int>(2 * j); }
      }
      if (hi < kInfinity && !in_active_[base + 1]) {
        const double s = hi - xj;
        if (s < -ftol * std::max(1.0, std::abs(hi)) && s < worst) { worst = s; p_id = m2 + static_cast<int>(2 * j + 1); }
      }
    }
    if (p_id < 0) {
      computeSubspacePoint(p);  // refinement from the final factorization
      for (int k = 0; k < q_; ++k) {
        // After a skipped (roundoff) constraint a multiplier may have turned negative: go on.
        if (!is_eq_[static_cast<std::size_t>(k)] && u_(k) < 0.0) goto restart;
      }
      return QpStatus::Solved;
    }

    const double b_p = rhs(p, p_id);
    double s_p = normalDotX(p_id) - b_p;
    double u_plus = 0.0;
    // Step 2: move towards satisfying constraint p, dropping blocking constraints on the way.
    for (;;) {
      if (++iterations > options_.max_iterations) return QpStatus::IterationLimit;
      if (deadline_s < std::numeric_limits<double>::infinity() && elapsed() > deadline_s) {
        return QpStatus::TimeLimit;
      }
      computeD(p_id);
      computeStep();
      double t1 = std::numeric_limits<double>::infinity();
      int k_block = -1;
      for (int k = 0; k < q_; ++k) {
        if (is_eq_[static_cast<std::size_t>(k)]) continue;
        const double rk = r_(k);
        if (rk > kTinyMultiplierStep) {
          const double ratio = u_(k) / rk;
          if (ratio < t1) { t1 = ratio; k_block = k; }
        }
      }
      double t2 = std::numeric_limits<double>::infinity();
      double zn = 0.0;
      if (!dependentD()) {
        zn = d_.tail(n - q_).squaredNorm();
        t2 = -s_p / zn;
      }
      if (k_block < 0 && !(t2 < std::numeric_limits<double>::infinity())) {
        // GI certificate of infeasibility. A violation within the primal tolerance is roundoff on
        // a degenerate vertex: leave p out of this run instead (the residual check still applies).
        if (-s_p <= options_.primal_tolerance * std::max(1.0, std::abs(b_p))) {
          in_active_[static_cast<std::size_t>(p_id)] = 2;
          skipped_.push_back(p_id);
          break;
        }
        return QpStatus::Infeasible;
      }
      if (!(t2 < std::numeric_limits<double>::infinity())) {
        // Pure dual step: the blocking constraint leaves, p's multiplier grows.
        if (q_ > 0) u_.head(q_).noalias() -= t1 * r_.head(q_);
        u_plus += t1;
        dropConstraint(k_block);
        continue;
      }
      const double t = std::min(t1, t2);
      x_.noalias() += t * z_;
      if (q_ > 0) u_.head(q_).noalias() -= t * r_.head(q_);
      u_plus += t;
      s_p += t * zn;
      if (t2 <= t1) {
        addConstraint(p_id, false, u_plus);
        break;
      }
      dropConstraint(k_block);
    }
    updateAx(p);
  }
}

void ActiveSetSolver::solveImpl(const QpProblem& p, QpResult& result) {
  start_time_ = nowSeconds();
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  if (n != n_ || m != m_) reserve(n, m);
  const auto m2 = static_cast<int>(2 * m);
  const bool warm = options_.warm_start;
  int iterations = 0;
  result.y_A.setZero();
  result.y_bounds.setZero();

  // 1. Hessian factorization (reused while H is bit-identical).
  const bool h_same = factor_valid_ && p.H == H_cache_;
  if (!h_same) {
    if (!factorHessian(p)) {
      factor_valid_ = false;
      result.status = QpStatus::InvalidInput;
      result.message.assign("invalid input: H is not positive semidefinite (Cholesky of H + rho I failed)");
      result.iterations = 0;
      return;
    }
  }
  prepareRows(p);

  // 2. Equalities: rows with lbA == ubA, bounds with lb == ub; zero rows are checked here.
  new_eq_ids_.clear();
  for (Eigen::Index i = 0; i < m; ++i) {
    if (zero_row_[static_cast<std::size_t>(i)]) {
      const double tol = options_.primal_tolerance;
      if (p.lbA(i) > tol * std::max(1.0, std::abs(p.lbA(i))) ||
          p.ubA(i) < -tol * std::max(1.0, std::abs(p.ubA(i)))) {
        result.status = QpStatus::Infeasible;
        result.message.assign("infeasible: a zero row of A has bounds that exclude 0");
        result.iterations = 0;
        state_valid_ = false;
        return;
      }
      continue;
    }
    if (p.lbA(i) == p.ubA(i)) new_eq_ids_.push_back(static_cast<int>(2 * i));
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    if (p.lb(j) == p.ub(j)) new_eq_ids_.push_back(m2 + static_cast<int>(2 * j));
  }
  bool eq_same = snapshot_valid_ && new_eq_ids_ == eq_ids_;
  if (eq_same) {
    for (int id : eq_ids_) {
      if (id < m2 && row_changed_[static_cast<std::size_t>(id >> 1)]) { eq_same = false; break; }
    }
  }

  bool reuse_state = warm && state_valid_ && eq_same;
  if (!eq_same) {
    eq_ids_ = new_eq_ids_;
    dep_eq_ids_.clear();
    J_ = Jinv_;
    q_ = 0;
    std::fill(in_active_.begin(), in_active_.end(), 0);
    for (int id : eq_ids_) {
      computeD(id);
      if (dependentD()) {
        dep_eq_ids_.push_back(id);
        continue;
      }
      addConstraint(id, true, 0.0);
    }
    q_eq_ = q_;
    Jeq_ = J_;
    Req_.topLeftCorner(q_eq_, q_eq_) = R_.topLeftCorner(q_eq_, q_eq_);
    eq_snapshot_ids_.assign(active_.begin(), active_.begin() + q_eq_);
    snapshot_valid_ = true;
    reuse_state = false;
  }
  if (reuse_state) {
    // Hot start: keep the factorization; drop entries that are no longer valid or whose row changed.
    for (int k = q_ - 1; k >= q_eq_; --k) {
      const int id = active_[static_cast<std::size_t>(k)];
      if (!isValidInequality(p, id) || (id < m2 && row_changed_[static_cast<std::size_t>(id >> 1)])) {
        dropConstraint(k);
      }
    }
  } else {
    if (eq_same) {
      J_ = Jeq_;
      R_.topLeftCorner(q_eq_, q_eq_) = Req_.topLeftCorner(q_eq_, q_eq_);
      q_ = q_eq_;
      std::fill(in_active_.begin(), in_active_.end(), 0);
      for (int k = 0; k < q_eq_; ++k) {
        active_[static_cast<std::size_t>(k)] = eq_snapshot_ids_[static_cast<std::size_t>(k)];
        in_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = 1;
        is_eq_[static_cast<std::size_t>(k)] = 1;
      }
    }
    if (warm) {
      for (int id : prev_ids_) {
        if (q_ >= n || !isValidInequality(p, id)) continue;
        computeD(id);
        if (dependentD()) continue;
        addConstraint(id, false, 0.0);
      }
    }
  }

  // 3. Dual active-set iterations (with the proximal outer loop for semidefinite H).
  const double deadline = options_.time_limit_s;
  QpStatus status = QpStatus::NumericalFailure;
  if (!prox_mode_) {
    g_eff_ = p.g;
    status = runDual(p, iterations, deadline);
  } else {
    if (!(warm && have_prev_x_)) x_prox_.setZero();
    const double gscale = std::max(1.0, p.g.cwiseAbs().maxCoeff());
    const double stop = 0.1 * options_.dual_tolerance * gscale;
    status = QpStatus::IterationLimit;
    for (int outer = 0; outer < options_.max_proximal_iterations; ++outer) {
      g_eff_ = p.g - rho_ * x_prox_;
      const QpStatus inner = runDual(p, iterations, deadline);
      if (inner != QpStatus::Solved) { status = inner; break; }
      dx_ = x_ - x_prox_;
      const double step = dx_.cwiseAbs().maxCoeff();
      x_prox_ = x_;
      if (rho_ * step <= stop || step <= 1e-15 * std::max(1.0, x_.cwiseAbs().maxCoeff())) {
        status = QpStatus::Solved;
        break;
      }
      // Unboundedness certificate: H d = 0, g'd < 0, d in the recession cone of the constraints.
      if (outer >= 2) {
        const double dn = dx_.norm();
        dx_ /= dn;
        w_.noalias() = p.H * dx_;
        const double hscale = std::max(1.0, p.H.cwiseAbs().maxCoeff());
        bool certificate = w_.cwiseAbs().maxCoeff() <= 1e-9 * hscale &&
                           p.g.dot(dx_) < -1e-9 * gscale;
        const double dtol = 1e-9;
        for (Eigen::Index i = 0; certificate && i < m; ++i) {
          const double ad = AT_.col(i).dot(dx_);
          if (ad > dtol * std::max(1.0, rownorm_(i)) && !isInfiniteBound(p.ubA(i))) certificate = false;
          if (ad < -dtol * std::max(1.0, rownorm_(i)) && !isInfiniteBound(p.lbA(i))) certificate = false;
        }
        for (Eigen::Index j = 0; certificate && j < n; ++j) {
          if (dx_(j) > dtol && !isInfiniteBound(p.ub(j))) certificate = false;
          if (dx_(j) < -dtol && !isInfiniteBound(p.lb(j))) certificate = false;
        }
        if (certificate) {
          status = QpStatus::DualInfeasible;
          break;
        }
      }
    }
  }

  // 4. Outputs. One refinement: x and u recomputed from the final factorization.
  result.x = x_;
  for (int k = 0; k < q_; ++k) {
    const int id = active_[static_cast<std::size_t>(k)];
    const double u = u_(k);
    const double y = (id & 1) ? u : -u;  // side 0 (lower/equality): y = -u; side 1 (upper): y = u
    if (id < m2) {
      result.y_A(id >> 1) = y;
    } else {
      result.y_bounds((id - m2) >> 1) = y;
    }
  }
  result.iterations = iterations;
  result.status = status;
  switch (status) {
    case QpStatus::Solved: result.message.assign("solved"); break;
    case QpStatus::Infeasible: result.message.assign("infeasible: the constraints admit no point"); break;
    case QpStatus::DualInfeasible: result.message.assign("dual infeasible: objective unbounded below"); break;
    case QpStatus::IterationLimit: result.message.assign("iteration limit reached"); break;
    case QpStatus::TimeLimit: result.message.assign("time limit reached"); break;
    default: result.message.assign("numerical failure"); break;
  }
  prev_ids_.clear();
  if (status == QpStatus::Solved) {
    for (int k = q_eq_; k < q_; ++k) prev_ids_.push_back(active_[static_cast<std::size_t>(k)]);
    state_valid_ = true;
    have_prev_x_ = true;
  } else {
    state_valid_ = false;
    have_prev_x_ = false;
  }
}

}  // namespace telewalk::qp
