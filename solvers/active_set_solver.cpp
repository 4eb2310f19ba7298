#include "solvers/active_set_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace telewalk::qp {

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr double kTinyMultiplierStep = 1e-14;  // r_k > this counts as a positive GI ratio entry
constexpr double kNoDeadline = std::numeric_limits<double>::infinity();

std::string_view levelName(bool reused_working_set, bool readded, bool reused_equalities) {
  if (reused_working_set) return "factorization";
  if (readded) return "active-set";
  if (reused_equalities) return "equalities";
  return "cold";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Options

std::optional<ActiveSetSolver::Options> ActiveSetSolver::Options::fromSettings(
    const SolverSettings& settings, std::string* error) {
  Options o;
  SettingsReader reader(settings, "active-set");
  readCommonOptions(reader, o, /*min_iterations=*/0);
  reader.read("feasibility_tolerance", o.feasibility_tolerance, 0.0, 1e-3);
  reader.read("linear_dependence_tolerance", o.linear_dependence_tolerance, 1e-16, 1e-2);
  reader.read("pd_tolerance", o.pd_tolerance, 0.0, 1e-2);
  reader.read("psd_tolerance", o.psd_tolerance, 0.0, 1e-1);
  reader.read("proximal_rho", o.proximal_rho, 1e-12, 1.0);
  reader.read("max_proximal_iterations", o.max_proximal_iterations, 1, 100'000'000);
  reader.read("memory_limit_mb", o.memory_limit_mb, 1.0, 1e7);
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
  if (max_iterations < 0) return fail("max_iterations", max_iterations, ">= 0 (0 = automatic)");
  if (!(time_limit_s > 0.0)) return fail("time_limit_s", time_limit_s, "> 0");
  if (!(primal_tolerance > 0.0)) return fail("primal_tolerance", primal_tolerance, "> 0");
  if (!(dual_tolerance > 0.0)) return fail("dual_tolerance", dual_tolerance, "> 0");
  if (!(gap_tolerance > 0.0)) return fail("gap_tolerance", gap_tolerance, "> 0");
  if (!(feasibility_tolerance >= 0.0)) return fail("feasibility_tolerance", feasibility_tolerance, ">= 0");
  if (!(linear_dependence_tolerance > 0.0 && linear_dependence_tolerance < 1.0)) {
    return fail("linear_dependence_tolerance", linear_dependence_tolerance, "in (0, 1)");
  }
  if (!(pd_tolerance >= 0.0)) return fail("pd_tolerance", pd_tolerance, ">= 0");
  if (!(psd_tolerance >= 0.0 && psd_tolerance < 1.0)) return fail("psd_tolerance", psd_tolerance, "in [0, 1)");
  if (!(proximal_rho > 0.0)) return fail("proximal_rho", proximal_rho, "> 0");
  if (max_proximal_iterations < 1) return fail("max_proximal_iterations", max_proximal_iterations, ">= 1");
  if (!(memory_limit_mb > 0.0)) return fail("memory_limit_mb", memory_limit_mb, "> 0");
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

std::string ActiveSetSolver::libraryVersion() const {
  return "telewalk active-set (Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
         "." + std::to_string(EIGEN_MINOR_VERSION) + ")";
}

double ActiveSetSolver::workspaceBytes(Eigen::Index n, Eigen::Index m) {
  const double dn = static_cast<double>(n);
  const double dm = static_cast<double>(m);
  // H_cache_, L_, V_, J_, R_ and the eigen solver's n x n, A' and A's copy, the rows' nonzero
  // column indices (int), vectors and index arrays.
  return 8.0 * (6.0 * dn * dn + 2.0 * dn * dm) + 4.0 * dn * dm + 64.0 * (dn + dm);
}

void ActiveSetSolver::reserve(Eigen::Index n, Eigen::Index m) {
  n_ = n;
  m_ = m;
  H_cache_.setZero(n, n);
  L_.setZero(n, n);
  V_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  AT_.setZero(n, m);
  A_copy_.setConstant(m, n, std::numeric_limits<double>::quiet_NaN());  // equal to no A
  beta_.setZero(n);
  x_.setZero(n);
  u_.setZero(n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  w_.setZero(n);
  b_act_.setZero(n);
  g_eff_.setZero(n);
  Ax_.setZero(m);
  rownorm_.setZero(m);
  x_prox_.setZero(n);
  dx_.setZero(n);
  eigen_ = std::make_unique<Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>>(n);  // preallocated for the PSD test
  const auto cap = static_cast<std::size_t>(n + m + 1);
  active_.assign(static_cast<std::size_t>(n + 1), -1);
  is_eq_.assign(static_cast<std::size_t>(n + 1), 0);
  for (auto* ids : {&eq_ids_, &new_eq_ids_, &dep_eq_ids_, &prev_ids_}) {
    ids->clear();
    ids->reserve(cap);
  }
  skipped_.clear();
  skipped_.reserve(static_cast<std::size_t>(2 * (n + m)));
  row_changed_.assign(static_cast<std::size_t>(m), 1);
  row_nnz_.assign(static_cast<std::size_t>(m), 0);
  row_cols_.assign(static_cast<std::size_t>(n * m), 0);
  nnz_total_ = 0;
  in_active_.assign(static_cast<std::size_t>(2 * (n + m)), 0);
  zero_row_.assign(static_cast<std::size_t>(m), 0);
  q_ = 0;
  q_eq_ = 0;
  level_ = Level::Nothing;
  explicit_ = false;
  have_prev_x_ = false;
  proximal_ = false;
}

void ActiveSetSolver::resetWarmStart() {
  level_ = Level::Nothing;
  explicit_ = false;
  have_prev_x_ = false;
  prev_ids_.clear();
  q_ = 0;
}

bool ActiveSetSolver::pastDeadline() const { return deadline_ < kNoDeadline && nowSeconds() > deadline_; }

namespace {
// y -= a x over len entries (no aliasing: a plain loop the compiler vectorizes without the
// alignment peeling and size dispatch of an Eigen expression, which dominate at lengths ~ 10-50).
inline void subtractScaled(double* __restrict y, const double* __restrict x, double a, Eigen::Index len) {
  for (Eigen::Index i = 0; i < len; ++i) y[i] -= a * x[i];
}

// Bitwise equal (implies ==; the callers fall back to == when it says no).
bool sameBits(const double* a, const double* b, Eigen::Index size) {
  return size == 0 || std::memcmp(a, b, static_cast<std::size_t>(size) * sizeof(double)) == 0;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// Factorization of H: L L' = H (or H + rho I when H is only semidefinite).

bool ActiveSetSolver::factorHessian(const QpProblem& p, QpResult& result) {
  const Eigen::Index n = n_;
  H_cache_ = p.H;
  double max_diag = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(p.H(i, i)));

  // Unblocked right-looking Cholesky in place on the lower triangle of L_ (column-major: every
  // update is a contiguous axpy). For the sizes this solver is for (n up to a few hundred) it does
  // fewer instructions than Eigen's blocked LLT, whose packing and kernels dominate at n = 26-50.
  // A pivot^2 <= pd_tolerance * max(1, max H_ii) (or not finite) stops it: not positive definite.
  auto cholesky = [&](double shift) {
    L_ = p.H;
    if (shift != 0.0) L_.diagonal().array() += shift;
    double* a = L_.data();
    const Eigen::Index ld = L_.outerStride();
    const double threshold = options_.pd_tolerance * max_diag;
    for (Eigen::Index j = 0; j < n; ++j) {
      double* cj = a + j * ld;
      const double pivot = cj[j];
      if (!(pivot > threshold) || !std::isfinite(pivot)) return false;
      const double ljj = std::sqrt(pivot);
      cj[j] = ljj;
      const double inv = 1.0 / ljj;
      for (Eigen::Index i = j + 1; i < n; ++i) cj[i] *= inv;
      for (Eigen::Index k = j + 1; k < n; ++k) {
        const double f = cj[k];
        if (f == 0.0) continue;
        subtractScaled(a + k * ld + k, cj + k, f, n - k);
      }
    }
    return true;
  };

  level_ = Level::Nothing;
  explicit_ = false;
  proximal_ = false;
  rho_ = 0.0;
  if (!cholesky(0.0)) {
    // Semidefinite or indefinite: the extreme eigenvalues decide, relative to the largest.
    eigen_->compute(p.H, Eigen::EigenvaluesOnly);
    const double lmin = eigen_->eigenvalues().minCoeff();
    const double lmax = eigen_->eigenvalues().maxCoeff();
    const double scale = std::max(std::abs(lmin), std::abs(lmax));
    if (eigen_->info() != Eigen::Success || !(lmin >= -options_.psd_tolerance * scale)) {
      char buffer[256];
      std::snprintf(buffer, sizeof(buffer),
                    "invalid input: H is not positive semidefinite: lambda_min %.6g, lambda_max %.6g "
                    "(accepted: lambda_min >= -%.3g max|lambda|)",
                    lmin, lmax, options_.psd_tolerance);
      result.message.assign(buffer);
      return false;
    }
    proximal_ = true;
    rho_ = std::max(options_.proximal_rho * max_diag, 10.0 * std::max(0.0, -lmin));
    bool ok = cholesky(rho_);
    for (int attempt = 0; attempt < 3 && !ok; ++attempt) {
      rho_ *= 10.0;
      ok = cholesky(rho_);
    }
    if (!ok) {
      result.message.assign("invalid input: the Cholesky of H + rho I failed (H too badly conditioned)");
      return false;
    }
  }
  level_ = Level::Hessian;
  return true;
}


// Copies the rows of A that changed into AT_ (and A_copy_), with their norms and nonzero columns,
// and marks zero rows. With `compare`, a row changed if any entry differs from A_copy_ (columns that
// are bitwise equal are skipped with one memcmp each: the MPC rewrites the rows of one sample, which
// touch two columns); without, every row counts as changed. Returns true if any row changed.
bool ActiveSetSolver::copyRows(const QpProblem& p, bool compare) {
  const Eigen::Index m = m_;
  const Eigen::Index n = n_;
  if (compare) {
    std::fill(row_changed_.begin(), row_changed_.end(), 0);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double* a = p.A.col(j).data();
      const double* c = A_copy_.col(j).data();
      if (sameBits(a, c, m)) continue;
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!(a[i] == c[i])) row_changed_[static_cast<std::size_t>(i)] = 1;
      }
    }
  } else {
    std::fill(row_changed_.begin(), row_changed_.end(), 1);
  }
  bool any = false;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!row_changed_[static_cast<std::size_t>(i)]) continue;
    any = true;
    double sq = 0.0;
    int nnz = 0;
    int* cols = row_cols_.data() + i * n;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double a = p.A(i, j);
      A_copy_(i, j) = a;
      AT_(j, i) = a;
      sq += a * a;
      if (a != 0.0) cols[nnz++] = static_cast<int>(j);
    }
    nnz_total_ += nnz - row_nnz_[static_cast<std::size_t>(i)];
    row_nnz_[static_cast<std::size_t>(i)] = nnz;
    rownorm_(i) = std::sqrt(sq);
  }
  if (!any) return false;
  const double max_norm = m > 0 ? rownorm_.maxCoeff() : 0.0;
  const double zero_level = 1e-14 * std::max(1.0, max_norm);
  for (Eigen::Index i = 0; i < m; ++i) zero_row_[static_cast<std::size_t>(i)] = rownorm_(i) <= zero_level ? 1 : 0;
  return true;
}

// A zero row is harmless when 0 is within its bounds; else the problem is infeasible, and the row
// itself (y_i = -1 at a violated lower bound, +1 at a violated upper one) is the certificate.
bool ActiveSetSolver::zeroRowsFeasible(const QpProblem& p) {
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (!zero_row_[static_cast<std::size_t>(i)]) continue;
    const double tol = options_.primal_tolerance;
    if (p.lbA(i) > tol * std::max(1.0, std::abs(p.lbA(i)))) {
      certificate_id_ = static_cast<int>(2 * i);
      return false;
    }
    if (p.ubA(i) < -tol * std::max(1.0, std::abs(p.ubA(i)))) {
      certificate_id_ = static_cast<int>(2 * i + 1);
      return false;
    }
  }
  return true;
}

// The equality ids of this problem into new_eq_ids_; true if they are those factorized last time
// and none of their rows changed.
bool ActiveSetSolver::collectEqualities(const QpProblem& p, bool rows_changed) {
  const auto m2 = static_cast<int>(2 * m_);
  new_eq_ids_.clear();
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (!zero_row_[static_cast<std::size_t>(i)] && p.lbA(i) == p.ubA(i)) new_eq_ids_.push_back(static_cast<int>(2 * i));
  }
  for (Eigen::Index j = 0; j < n_; ++j) {
    if (p.lb(j) == p.ub(j)) new_eq_ids_.push_back(m2 + static_cast<int>(2 * j));
  }
  if (new_eq_ids_ != eq_ids_) return false;
  if (!rows_changed) return true;
  for (int id : eq_ids_) {
    if (id < m2 && row_changed_[static_cast<std::size_t>(id >> 1)]) return false;
  }
  return true;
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

double ActiveSetSolver::normalAbsDotX(int id) const {
  const auto m2 = static_cast<int>(2 * m_);
  if (id >= m2) return std::abs(x_((id - m2) >> 1));
  const int i = id >> 1;
  if (sparseRow(i)) {
    const int* cols = row_cols_.data() + static_cast<Eigen::Index>(i) * n_;
    double sum = 0.0;
    for (int k = 0; k < row_nnz_[static_cast<std::size_t>(i)]; ++k) sum += std::abs(AT_(cols[k], i) * x_(cols[k]));
    return sum;
  }
  return AT_.col(i).cwiseProduct(x_).cwiseAbs().sum();
}

// c = L^-1 n_id (for a bound only the rows from j on are nonzero).
void ActiveSetSolver::applyInverseFactor(int id, Eigen::Ref<Eigen::VectorXd> c) const {
  const auto m2 = static_cast<int>(2 * m_);
  const double sign = (id & 1) ? -1.0 : 1.0;
  if (id < m2) {
    c = sign * AT_.col(id >> 1);
    forwardSubstitute(c);  // skips the leading zeros of a sparse row
    return;
  }
  const Eigen::Index j = (id - m2) >> 1;
  const Eigen::Index k = n_ - j;
  c.head(j).setZero();
  c.tail(k).setZero();
  c(j) = sign;
  L_.bottomRightCorner(k, k).triangularView<Eigen::Lower>().solveInPlace(c.tail(k));
}

// M = L^-1 M in place, column-oriented forward substitution (contiguous axpys with the columns of
// L; an exactly zero entry, as the leading part of a bound's unit column, skips its update).
void ActiveSetSolver::forwardSubstitute(Eigen::Ref<Eigen::MatrixXd> M) const {
  const Eigen::Index n = n_;
  const double* l = L_.data();
  const Eigen::Index ld = L_.outerStride();
  for (Eigen::Index c = 0; c < M.cols(); ++c) {
    double* x = M.col(c).data();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (x[j] == 0.0) continue;
      const double* lj = l + j * ld;
      const double xj = x[j] / lj[j];
      x[j] = xj;
      const Eigen::Index len = n - j - 1;
      subtractScaled(x + j + 1, lj + j + 1, xj, len);
    }
  }
}

// Householder QR of M = L^-1 A_eq' (all columns by one triangular solve), right-looking: each new
// reflector is applied to the remaining columns at once. A column whose part below the current rank
// is negligible against its norm is dependent: set aside, checked at the final x.
void ActiveSetSolver::factorEqualities(const QpProblem&) {
  const Eigen::Index n = n_;
  const auto m2 = static_cast<int>(2 * m_);
  eq_ids_ = new_eq_ids_;
  dep_eq_ids_.clear();
  std::fill(in_active_.begin(), in_active_.end(), 0);
  q_ = 0;
  const auto ne = static_cast<Eigen::Index>(std::min<std::size_t>(eq_ids_.size(), static_cast<std::size_t>(n)));
  // More equality candidates than n: the extra ones are dependent or inconsistent by count; they go
  // through the same per-column test one at a time below.
  auto M = J_.leftCols(ne);  // J_ is free until formExplicitFactorization()
  for (Eigen::Index c = 0; c < ne; ++c) {
    const int id = eq_ids_[static_cast<std::size_t>(c)];
    const double sign = (id & 1) ? -1.0 : 1.0;
    if (id < m2) {
      M.col(c) = sign * AT_.col(id >> 1);
    } else {
      M.col(c).setZero();
      M((id - m2) >> 1, c) = sign;
    }
  }
  if (ne > 0) forwardSubstitute(M);
  auto addColumn = [&](int id, Eigen::Ref<Eigen::VectorXd> col, double full, Eigen::Index next, Eigen::Index last) {
    const Eigen::Index free = n - q_;
    const double part = free > 0 ? col.tail(free).norm() : 0.0;
    if (!(part > options_.linear_dependence_tolerance * full)) {
      dep_eq_ids_.push_back(id);
      return;
    }
    auto v = V_.col(q_).tail(free);
    v = col.tail(free);
    const double alpha = v(0) > 0.0 ? -part : part;
    v(0) -= alpha;
    const double vv = v.squaredNorm();
    beta_(q_) = vv > 0.0 ? 2.0 / vv : 0.0;
    R_.col(q_).head(q_) = col.head(q_);
    R_(q_, q_) = alpha;
    for (Eigen::Index c = next; c < last; ++c) {  // the reflection on the columns still to come
      auto rest = M.col(c).tail(free);
      const double f = beta_(q_) * v.dot(rest);
      if (f != 0.0) rest -= f * v;
    }
    active_[static_cast<std::size_t>(q_)] = id;
    is_eq_[static_cast<std::size_t>(q_)] = 1;
    in_active_[static_cast<std::size_t>(id)] = 1;
    ++q_;
  };
  for (Eigen::Index c = 0; c < ne; ++c) {
    // The norm of L^-1 n is kept by the reflections: compute it from the untouched head and tail.
    const double full = M.col(c).norm();
    addColumn(eq_ids_[static_cast<std::size_t>(c)], M.col(c), full, c + 1, ne);
  }
  for (std::size_t c = static_cast<std::size_t>(ne); c < eq_ids_.size(); ++c) {
    auto col = d_.head(n);
    applyInverseFactor(eq_ids_[c], col);
    const double full = col.norm();
    for (int k = 0; k < q_; ++k) {
      auto t = col.tail(n - k);
      t -= (beta_(k) * V_.col(k).tail(n - k).dot(t)) * V_.col(k).tail(n - k);
    }
    addColumn(eq_ids_[c], col, full, 0, 0);
  }
  q_eq_ = q_;
  level_ = Level::Equalities;
  explicit_ = false;
}

// The minimizer on the equalities from the compact QR, for the linear term g_eff_:
// with t = Q' L^-1 g and y1 = R^-T b: x = L^-T Q [y1; -t2], u = R^-1 (y1 + t1).
void ActiveSetSolver::equalityPoint(const QpProblem& p) {
  const Eigen::Index n = n_;
  const int q = q_eq_;
  auto t = w_.head(n);
  t = g_eff_;
  forwardSubstitute(t);
  for (int k = 0; k < q; ++k) {
    auto tk = t.tail(n - k);
    tk -= (beta_(k) * V_.col(k).tail(n - k).dot(tk)) * V_.col(k).tail(n - k);
  }
  auto z = z_.head(n);
  z.tail(n - q) = -t.tail(n - q);
  if (q > 0) {
    auto y1 = b_act_.head(q);
    for (int k = 0; k < q; ++k) y1(k) = rhs(p, active_[static_cast<std::size_t>(k)]);
    R_.topLeftCorner(q, q).transpose().triangularView<Eigen::Lower>().solveInPlace(y1);
    z.head(q) = y1;
    auto u = u_.head(q);
    u = y1 + t.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u);
  }
  for (int k = q - 1; k >= 0; --k) {
    auto zk = z.tail(n - k);
    zk -= (beta_(k) * V_.col(k).tail(n - k).dot(zk)) * V_.col(k).tail(n - k);
  }
  // x = L^-T z: back substitution with dot products over the contiguous columns of L.
  const double* l = L_.data();
  const Eigen::Index ld = L_.outerStride();
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* lj = l + j * ld;
    double sum = z(j);
    for (Eigen::Index i = j + 1; i < n; ++i) sum -= lj[i] * z(i);
    z(j) = sum / lj[j];
  }
  x_ = z;
}

// J = L^-T Q: the triangular inverse column by column (back substitution with L', contiguous dot
// products over the columns of L), then the q_eq equality reflections from the right.
void ActiveSetSolver::formExplicitFactorization() {
  const Eigen::Index n = n_;
  for (Eigen::Index i = 0; i < n; ++i) {
    auto col = J_.col(i);
    col(i) = 1.0 / L_(i, i);
    for (Eigen::Index k = i - 1; k >= 0; --k) {
      const Eigen::Index len = i - k;
      col(k) = -L_.col(k).segment(k + 1, len).dot(col.segment(k + 1, len)) / L_(k, k);
    }
    col.tail(n - i - 1).setZero();
  }
  auto w = w_.head(n);
  for (int k = 0; k < q_eq_; ++k) {
    const Eigen::Index free = n - k;
    w.noalias() = J_.rightCols(free) * V_.col(k).tail(free);
    J_.rightCols(free).noalias() -= (beta_(k) * w) * V_.col(k).tail(free).transpose();
  }
  explicit_ = true;
}

void ActiveSetSolver::computeD(int id) {
  const auto m2 = static_cast<int>(2 * m_);
  if (id < m2) {
    const int i = id >> 1;
    if (sparseRow(i)) {
      // J' a over the nonzeros of a: rows of J (strided), a few instead of n.
      const int* cols = row_cols_.data() + static_cast<Eigen::Index>(i) * n_;
      d_.setZero();
      for (int k = 0; k < row_nnz_[static_cast<std::size_t>(i)]; ++k) {
        d_.noalias() += AT_(cols[k], i) * J_.row(cols[k]).transpose();
      }
    } else {
      d_.noalias() = J_.transpose() * AT_.col(i);
    }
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
    auto v = z_.head(k);  // z_ is free here: the step was taken
    v = d_.tail(k);
    const double sigma = v.norm();
    const double alpha = v(0) > 0.0 ? -sigma : sigma;
    v(0) -= alpha;
    const double vv = v.squaredNorm();
    if (vv > 0.0) {
      auto w = w_.head(n);
      w.noalias() = J_.rightCols(k) * v;
      J_.rightCols(k).noalias() -= ((2.0 / vv) * w) * v.transpose();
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

// One step of iterative refinement on the working set: the residual r = b - N'x of the active
// constraints, computed from the problem data, is removed by dx = J1 R^-T r (so N'dx = r), and the
// multipliers follow with du = R^-1 R^-T r (so that H dx = N du keeps stationarity).
void ActiveSetSolver::refineOnWorkingSet(const QpProblem& p) {
  const int q = q_;
  if (q == 0) return;
  updateAx();
  auto r = b_act_.head(q);
  for (int k = 0; k < q; ++k) {
    const int id = active_[static_cast<std::size_t>(k)];
    r(k) = rhs(p, id) - normalDotX(id);
  }
  R_.topLeftCorner(q, q).transpose().triangularView<Eigen::Lower>().solveInPlace(r);
  x_.noalias() += J_.leftCols(q) * r;
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r);
  u_.head(q) += r;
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

void ActiveSetSolver::readdPreviousInequalities(const QpProblem& p) {
  for (int id : prev_ids_) {
    if (q_ >= n_ || !isValidInequality(p, id) || in_active_[static_cast<std::size_t>(id)]) continue;
    computeD(id);
    if (dependentD()) continue;
    addConstraint(id, false, 0.0);
  }
}

void ActiveSetSolver::dropChangedInequalities(const QpProblem& p, bool rows_changed) {
  const auto m2 = static_cast<int>(2 * m_);
  for (int k = q_ - 1; k >= q_eq_; --k) {
    const int id = active_[static_cast<std::size_t>(k)];
    const bool row_changed = rows_changed && id < m2 && row_changed_[static_cast<std::size_t>(id >> 1)];
    if (row_changed || !isValidInequality(p, id)) dropConstraint(k);
  }
}

// A x, over the nonzeros only when A is sparse (under a quarter full: the MPC's rows have 2 of 50).
void ActiveSetSolver::updateAx() {
  if (m_ <= 0) return;
  if (4 * nnz_total_ > m_ * n_) {
    Ax_.noalias() = AT_.transpose() * x_;
    return;
  }
  for (Eigen::Index i = 0; i < m_; ++i) {
    const int* cols = row_cols_.data() + i * n_;
    double sum = 0.0;
    for (int k = 0; k < row_nnz_[static_cast<std::size_t>(i)]; ++k) sum += AT_(cols[k], i) * x_(cols[k]);
    Ax_(i) = sum;
  }
}

// Step 1 of GI: the most violated constraint not in the working set (row slack scaled by the
// normal's norm), or -1.
int ActiveSetSolver::mostViolated(const QpProblem& p) const {
  const auto m2 = static_cast<int>(2 * m_);
  const double ftol = options_.feasibility_tolerance;
  int p_id = -1;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (zero_row_[static_cast<std::size_t>(i)] || p.lbA(i) == p.ubA(i)) continue;
    const double ax = Ax_(i);
    const double lo = p.lbA(i);
    const double hi = p.ubA(i);
    // in_active_: 1 = in the working set, 2 = skipped for this run (roundoff, see runDual).
    if (lo > -kInfinity && !in_active_[static_cast<std::size_t>(2 * i)]) {
      const double s = ax - lo;
      if (s < -ftol * std::max(1.0, std::abs(lo)) && s / rownorm_(i) < worst) {
        worst = s / rownorm_(i);
        p_id = static_cast<int>(2 * i);
      }
    }
    if (hi < kInfinity && !in_active_[static_cast<std::size_t>(2 * i + 1)]) {
      const double s = hi - ax;
      if (s < -ftol * std::max(1.0, std::abs(hi)) && s / rownorm_(i) < worst) {
        worst = s / rownorm_(i);
        p_id = static_cast<int>(2 * i + 1);
      }
    }
  }
  for (Eigen::Index j = 0; j < n_; ++j) {
    const double lo = p.lb(j);
    const double hi = p.ub(j);
    if (lo == hi) continue;
    const double xj = x_(j);
    const auto base = static_cast<std::size_t>(m2 + 2 * j);
    if (lo > -kInfinity && !in_active_[base]) {
      const double s = xj - lo;
      if (s < -ftol * std::max(1.0, std::abs(lo)) && s < worst) { worst = s; p_id = static_cast<int>(base); }
    }
    if (hi < kInfinity && !in_active_[base + 1]) {
      const double s = hi - xj;
      if (s < -ftol * std::max(1.0, std::abs(hi)) && s < worst) { worst = s; p_id = static_cast<int>(base + 1); }
    }
  }
  return p_id;
}

// Inequalities with a wrong-sign multiplier leave the working set (most negative first); x and u
// are recomputed after each. False when the iteration limit is hit.
bool ActiveSetSolver::dropNegativeMultipliers(const QpProblem& p, int& iterations) {
  for (;;) {
    int worst = -1;
    double most = 0.0;
    for (int k = q_eq_; k < q_; ++k) {
      if (u_(k) < most) {
        most = u_(k);
        worst = k;
      }
    }
    if (worst < 0) return true;
    dropConstraint(worst);
    ++dropped_;
    if (++iterations > iteration_limit_) return false;
    computeSubspacePoint(p);
  }
}

// The dual active-set iterations from the current working set with linear term g_eff_.
QpStatus ActiveSetSolver::runDual(const QpProblem& p, int& iterations) {
  const Eigen::Index n = n_;
  for (int id : skipped_) {
    if (in_active_[static_cast<std::size_t>(id)] == 2) in_active_[static_cast<std::size_t>(id)] = 0;
  }
  skipped_.clear();
  if (!explicit_) {
    // Only the equalities so far: their minimizer from the compact QR; J is formed only if an
    // inequality has to enter.
    equalityPoint(p);
    updateAx();
    if (mostViolated(p) < 0) return QpStatus::Solved;
    formExplicitFactorization();
  }
  computeSubspacePoint(p);
  for (;;) {
    if (!dropNegativeMultipliers(p, iterations)) return QpStatus::IterationLimit;
    updateAx();
    bool refined = false;
    for (;;) {
      const int p_id = mostViolated(p);
      if (p_id < 0) {
        computeSubspacePoint(p);  // x and u from the final factorization
        refineOnWorkingSet(p);
        refined = true;
        break;
      }
      const double b_p = rhs(p, p_id);
      double s_p = normalDotX(p_id) - b_p;
      double u_plus = 0.0;
      // Step 2: move towards satisfying constraint p, dropping blocking constraints on the way.
      for (;;) {
        if (++iterations > iteration_limit_) return QpStatus::IterationLimit;
        if (pastDeadline()) return QpStatus::TimeLimit;
        computeD(p_id);
        computeStep();
        double t1 = std::numeric_limits<double>::infinity();
        int k_block = -1;
        for (int k = q_eq_; k < q_; ++k) {
          const double rk = r_(k);
          if (rk > kTinyMultiplierStep && u_(k) / rk < t1) {
            t1 = u_(k) / rk;
            k_block = k;
          }
        }
        double t2 = std::numeric_limits<double>::infinity();
        double zn = 0.0;
        if (!dependentD()) {
          zn = d_.tail(n - q_).squaredNorm();
          t2 = -s_p / zn;
        }
        if (k_block < 0 && !(t2 < std::numeric_limits<double>::infinity())) {
          // GI certificate of infeasibility: n_p = N r with r <= 0 on the active inequalities. A
          // violation within the primal tolerance of p's own row is roundoff on a degenerate
          // vertex: leave p out of this run instead (the residual check still applies).
          const double scale = std::max({1.0, std::abs(b_p), normalAbsDotX(p_id)});
          if (-s_p <= options_.primal_tolerance * scale) {
            in_active_[static_cast<std::size_t>(p_id)] = 2;
            skipped_.push_back(p_id);
            break;
          }
          certificate_id_ = p_id;
          infeasible_reason_ = "no primal or dual step (GI certificate)";
          return QpStatus::Infeasible;
        }
        if (!(t2 < std::numeric_limits<double>::infinity())) {
          // Pure dual step: the blocking constraint leaves, p's multiplier grows.
          if (q_ > 0) u_.head(q_).noalias() -= t1 * r_.head(q_);
          u_plus += t1;
          dropConstraint(k_block);
          ++dropped_;
          continue;
        }
        const double t = std::min(t1, t2);
        x_.noalias() += t * z_;
        if (q_ > 0) u_.head(q_).noalias() -= t * r_.head(q_);
        u_plus += t;
        s_p += t * zn;
        if (t2 <= t1) {
          addConstraint(p_id, false, u_plus);
          ++added_;
          break;
        }
        dropConstraint(k_block);
        ++dropped_;
      }
      updateAx();
    }
    if (!refined) continue;
    // After a skipped (roundoff) constraint a multiplier may have turned negative: go on.
    bool negative = false;
    for (int k = q_eq_; k < q_ && !negative; ++k) negative = u_(k) < 0.0;
    if (!negative) return QpStatus::Solved;
  }
}

// Dependent equalities were skipped when the equalities entered: they must hold at the final x,
// within the roundoff scale of their own row. The violated side is the certificate's constraint.
QpStatus ActiveSetSolver::checkDependentEqualities(const QpProblem& p) {
  if (dep_eq_ids_.empty()) return QpStatus::Solved;
  updateAx();
  for (int id : dep_eq_ids_) {
    const double b = rhs(p, id);
    const double s = normalDotX(id) - b;
    const double scale = std::max({1.0, std::abs(b), normalAbsDotX(id)});
    if (std::abs(s) <= options_.primal_tolerance * scale) continue;
    certificate_id_ = s < 0.0 ? id : (id | 1);  // a'x < b: the lower side is violated
    infeasible_reason_ = "inconsistent dependent equality";
    if (!explicit_) formExplicitFactorization();
    return QpStatus::Infeasible;
  }
  return QpStatus::Solved;
}

// Weights w_p = 1, w_k = -r_k (r = R^-1 J1' n_p over the working set) combine the violated
// constraint and the working set to 0 with a positive right-hand side; mapped to the multiplier
// signs (lower side: y = -w, upper side: y = w).
void ActiveSetSolver::writeCertificate(int violated_id, QpResult& result) {
  const auto m2 = static_cast<int>(2 * m_);
  result.y_A.setZero();
  result.y_bounds.setZero();
  auto put = [&](int id, double w) {
    const double y = (id & 1) ? w : -w;
    if (id < m2) {
      result.y_A(id >> 1) += y;
    } else {
      result.y_bounds((id - m2) >> 1) += y;
    }
  };
  put(violated_id, 1.0);
  if (explicit_ && q_ > 0) {
    computeD(violated_id);
    r_.head(q_) = d_.head(q_);
    R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r_.head(q_));
    for (int k = 0; k < q_; ++k) {
      const double w = is_eq_[static_cast<std::size_t>(k)] ? -r_(k) : std::max(0.0, -r_(k));
      put(active_[static_cast<std::size_t>(k)], w);
    }
  }
  result.has_certificate = true;
}

void ActiveSetSolver::writeMultipliers(QpResult& result) const {
  const auto m2 = static_cast<int>(2 * m_);
  result.y_A.setZero();
  result.y_bounds.setZero();
  for (int k = 0; k < q_; ++k) {
    const int id = active_[static_cast<std::size_t>(k)];
    const double y = (id & 1) ? u_(k) : -u_(k);  // side 0 (lower/equality): y = -u; side 1: y = u
    if (id < m2) {
      result.y_A(id >> 1) = y;
    } else {
      result.y_bounds((id - m2) >> 1) = y;
    }
  }
}

// Unboundedness certificate of the proximal loop: H d = 0, g'd < 0, d in the recession cone.
bool ActiveSetSolver::unboundedDirection(const QpProblem& p) {
  const double dn = dx_.norm();
  if (!(dn > 0.0)) return false;
  dx_ /= dn;
  w_.noalias() = p.H * dx_;
  const double hscale = std::max(1.0, p.H.cwiseAbs().maxCoeff());
  const double gscale = std::max(1.0, p.g.cwiseAbs().maxCoeff());
  if (!(w_.cwiseAbs().maxCoeff() <= 1e-9 * hscale && p.g.dot(dx_) < -1e-9 * gscale)) return false;
  const double dtol = 1e-9;
  for (Eigen::Index i = 0; i < m_; ++i) {
    const double ad = AT_.col(i).dot(dx_);
    if (ad > dtol * std::max(1.0, rownorm_(i)) && !isInfiniteBound(p.ubA(i))) return false;
    if (ad < -dtol * std::max(1.0, rownorm_(i)) && !isInfiniteBound(p.lbA(i))) return false;
  }
  for (Eigen::Index j = 0; j < n_; ++j) {
    if (dx_(j) > dtol && !isInfiniteBound(p.ub(j))) return false;
    if (dx_(j) < -dtol && !isInfiniteBound(p.lb(j))) return false;
  }
  return true;
}

// Semidefinite H: min 1/2 x'Hx + g'x + rho/2 |x - x_k|^2 until the proximal step vanishes.
QpStatus ActiveSetSolver::proximalLoop(const QpProblem& p, int& iterations) {
  if (!(options_.warm_start && have_prev_x_)) x_prox_.setZero();
  const double gscale = std::max(1.0, p.g.cwiseAbs().maxCoeff());
  const double stop = 0.1 * options_.dual_tolerance * gscale;
  for (int outer = 0; outer < options_.max_proximal_iterations; ++outer) {
    g_eff_ = p.g - rho_ * x_prox_;
    const QpStatus inner = runDual(p, iterations);
    proximal_rounds_ = outer + 1;
    if (inner != QpStatus::Solved) return inner;
    dx_ = x_ - x_prox_;
    const double step = dx_.cwiseAbs().maxCoeff();
    x_prox_ = x_;
    if (rho_ * step <= stop || step <= 1e-15 * std::max(1.0, x_.cwiseAbs().maxCoeff())) return QpStatus::Solved;
    if (outer >= 2 && unboundedDirection(p)) return QpStatus::DualInfeasible;
  }
  return QpStatus::IterationLimit;
}

void ActiveSetSolver::solveImpl(const QpProblem& p, const QpDataChange& change, QpResult& result) {
  const double start = nowSeconds();
  deadline_ = std::isfinite(options_.time_limit_s) ? start + options_.time_limit_s : kNoDeadline;
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  result.iterations = 0;
  QpSolveSummary& summary = result.summary;
  const double bytes = workspaceBytes(n, m);
  if (bytes > options_.memory_limit_mb * 1024.0 * 1024.0) {
    char buffer[256];
    std::snprintf(buffer, sizeof(buffer),
                  "invalid input: too large for the dense active-set solver: n = %lld, m = %lld needs "
                  "%.0f MB of workspace (memory_limit_mb = %.0f)",
                  static_cast<long long>(n), static_cast<long long>(m), bytes / (1024.0 * 1024.0),
                  options_.memory_limit_mb);
    result.status = QpStatus::InvalidInput;
    result.message.assign(buffer);
    summary.stop_reason = "workspace too large";
    return;
  }
  if (n != n_ || m != m_) reserve(n, m);
  iteration_limit_ = options_.max_iterations > 0 ? options_.max_iterations : static_cast<int>(1000 + 10 * (n + m));
  added_ = dropped_ = 0;
  proximal_rounds_ = 0;
  certificate_id_ = -1;
  int iterations = 0;
  if (!options_.warm_start) resetWarmStart();

  auto finish = [&](QpStatus status, std::string_view reason) {
    result.status = status;
    result.iterations = iterations;
    summary.constraints_added = added_;
    summary.constraints_dropped = dropped_;
    summary.active_constraints = q_;
    summary.proximal_rounds = proximal_rounds_;
    summary.stop_reason = reason;
  };

  // 1. Hessian factorization, reused while H is bit-identical (or the caller says so).
  const bool h_same = level_ >= Level::Hessian &&
                      (change.hessian == DataChange::Unchanged ||
                       (change.hessian == DataChange::Unknown &&
                        (sameBits(p.H.data(), H_cache_.data(), p.H.size()) || p.H == H_cache_)));
  if (!h_same && !factorHessian(p, result)) {
    summary.warm_start = "cold";
    finish(QpStatus::InvalidInput, "H not positive semidefinite");
    return;
  }
  const bool trust_rows = change.constraint_matrix == DataChange::Unchanged && level_ >= Level::Equalities && h_same;
  const bool rows_changed = trust_rows ? false : copyRows(p, change.constraint_matrix != DataChange::Changed);
  if (!zeroRowsFeasible(p)) {
    // The rows were copied: nothing above the Hessian factorization may be reused next time.
    level_ = std::min(level_, Level::Hessian);
    explicit_ = false;
    q_ = 0;
    summary.warm_start = "cold";
    writeCertificate(certificate_id_, result);
    finish(QpStatus::Infeasible, "a zero row of A has bounds that exclude 0");
    result.message.assign("infeasible: a zero row of A has bounds that exclude 0");
    return;
  }

  // 2. Equalities (compact QR), reused while the same rows are equalities and unchanged.
  const bool same_equality_rows = collectEqualities(p, rows_changed);
  const bool eq_same = level_ >= Level::Equalities && same_equality_rows;
  if (!eq_same) factorEqualities(p);

  // 3. The working set: the last one with its factorization, or the last active inequalities
  //    re-added to the equalities, or the equalities alone.
  const bool reuse_working_set = options_.warm_start && level_ == Level::WorkingSet && h_same && eq_same;
  bool readded = false;
  if (reuse_working_set) {
    dropChangedInequalities(p, rows_changed);
  } else {
    for (int k = q_eq_; k < q_; ++k) in_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = 0;
    q_ = q_eq_;
    explicit_ = false;
    level_ = Level::Equalities;
    if (options_.warm_start && !prev_ids_.empty()) {
      formExplicitFactorization();
      readdPreviousInequalities(p);
      readded = q_ > q_eq_;
    }
  }
  summary.warm_start = levelName(reuse_working_set, readded, eq_same);

  // 4. Dual active-set iterations (with the proximal outer loop for semidefinite H), then the
  //    dependent equalities at the final x.
  QpStatus status;
  if (proximal_) {
    status = proximalLoop(p, iterations);
  } else {
    g_eff_ = p.g;
    status = runDual(p, iterations);
  }
  if (status == QpStatus::Solved) status = checkDependentEqualities(p);

  // 5. Outputs.
  result.x = x_;
  std::string_view reason;
  switch (status) {
    case QpStatus::Solved:
      writeMultipliers(result);
      result.message.assign("solved");
      reason = "no violated constraint";
      break;
    case QpStatus::Infeasible:
      writeCertificate(certificate_id_, result);
      result.message.assign("infeasible: the constraints admit no point (Farkas certificate in y)");
      reason = infeasible_reason_;
      break;
    case QpStatus::DualInfeasible:
      writeMultipliers(result);
      result.message.assign("dual infeasible: objective unbounded below");
      reason = "unbounded direction";
      break;
    case QpStatus::IterationLimit:
      writeMultipliers(result);
      result.message.assign(proximal_rounds_ >= options_.max_proximal_iterations ? "proximal iteration limit reached"
                                                                                  : "iteration limit reached");
      reason = "iteration limit";
      break;
    case QpStatus::TimeLimit:
      writeMultipliers(result);
      result.message.assign("time limit reached");
      reason = "time limit";
      break;
    default:
      writeMultipliers(result);
      result.message.assign("numerical failure");
      reason = "numerical failure";
      break;
  }
  finish(status, reason);

  // 6. What the next solve may reuse.
  prev_ids_.clear();
  if (status == QpStatus::Solved) {
    for (int k = q_eq_; k < q_; ++k) prev_ids_.push_back(active_[static_cast<std::size_t>(k)]);
    level_ = explicit_ ? Level::WorkingSet : Level::Equalities;
    have_prev_x_ = true;
  } else {
    // J and R may be mid-iteration; the Hessian and equality factorizations are still valid.
    level_ = std::min(level_, Level::Equalities);
    explicit_ = false;
    have_prev_x_ = false;
  }
}

}  // namespace telewalk::qp
