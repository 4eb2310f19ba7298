#include "solvers/nlp/nlp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace telewalk::nlp {

namespace {

std::string format(const char* fmt, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), fmt, args...);
  return buffer;
}

std::string checkBounds(const char* name, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower(i)) || std::isnan(upper(i)))
      return format("%s bound %d is NaN (use +-inf for none)", name, static_cast<int>(i));
    if (lower(i) > upper(i))
      return format("%s bound %d: lower %.17g > upper %.17g", name, static_cast<int>(i), lower(i), upper(i));
    if (lower(i) >= kInfinity || upper(i) <= -kInfinity)
      return format("%s bound %d: [%.17g, %.17g] admits no finite value", name, static_cast<int>(i), lower(i),
                    upper(i));
  }
  return {};
}

// Indices in range, lower triangle if asked, no (row, col) twice. Sorting keys in s.scratch_keys
// (capacity kept) allocates nothing after the first call at a size.
std::string checkTriplets(const char* name, const Eigen::VectorXi& rows, const Eigen::VectorXi& cols, int num_rows,
                          int num_cols, bool lower_triangle, std::vector<std::int64_t>& keys) {
  keys.clear();
  for (Eigen::Index k = 0; k < rows.size(); ++k) {
    const int r = rows(k), c = cols(k);
    if (r < 0 || r >= num_rows || c < 0 || c >= num_cols)
      return format("%s entry %d at (%d, %d) is out of range (%d x %d)", name, static_cast<int>(k), r, c, num_rows,
                    num_cols);
    if (lower_triangle && r < c)
      return format("%s entry %d at (%d, %d) is above the diagonal (declare the lower triangle, row >= col)", name,
                    static_cast<int>(k), r, c);
    keys.push_back((static_cast<std::int64_t>(r) * num_cols + c) * rows.size() + k);
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 1; i < keys.size(); ++i) {
    const std::int64_t a = keys[i - 1] / rows.size(), b = keys[i] / rows.size();
    if (a == b) {
      return format("%s entries %d and %d are both at (%d, %d)", name, static_cast<int>(keys[i - 1] % rows.size()),
                    static_cast<int>(keys[i] % rows.size()), static_cast<int>(a / num_cols),
                    static_cast<int>(a % num_cols));
    }
  }
  return {};
}

bool allFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

std::string readStructure(const NlpProblem& problem, NlpStructure& s) {
  const NlpDimensions d = problem.dimensions();
  s.dimensions = d;
  if (d.variables <= 0) return format("%d variables (need at least 1)", d.variables);
  if (d.constraints < 0 || d.jacobian_nonzeros < 0 || d.hessian_nonzeros < 0 || d.residuals < 0 ||
      d.residual_jacobian_nonzeros < 0)
    return format("negative size: %d constraints, %d Jacobian, %d Hessian, %d residuals, %d residual Jacobian "
                  "nonzeros",
                  d.constraints, d.jacobian_nonzeros, d.hessian_nonzeros, d.residuals, d.residual_jacobian_nonzeros);
  if (d.hessian == HessianSource::None && d.hessian_nonzeros != 0)
    return format("%d Hessian nonzeros declared with HessianSource::None", d.hessian_nonzeros);
  if (d.residuals == 0 && d.residual_jacobian_nonzeros != 0)
    return format("%d residual Jacobian nonzeros declared without residuals", d.residual_jacobian_nonzeros);
  const int n = d.variables, m = d.constraints;
  const int nnz_h = d.hessian == HessianSource::Exact ? d.hessian_nonzeros : 0;
  if (s.x_lower.size() != n) {
    s.x_lower.setConstant(n, -kInfinity);
    s.x_upper.setConstant(n, kInfinity);
  }
  if (s.g_lower.size() != m) {
    s.g_lower.setConstant(m, -kInfinity);
    s.g_upper.setConstant(m, kInfinity);
  }
  if (s.jacobian_rows.size() != d.jacobian_nonzeros) {
    s.jacobian_rows.setZero(d.jacobian_nonzeros);
    s.jacobian_cols.setZero(d.jacobian_nonzeros);
  }
  if (s.hessian_rows.size() != nnz_h) {
    s.hessian_rows.setZero(nnz_h);
    s.hessian_cols.setZero(nnz_h);
  }
  if (s.residual_rows.size() != d.residual_jacobian_nonzeros) {
    s.residual_rows.setZero(d.residual_jacobian_nonzeros);
    s.residual_cols.setZero(d.residual_jacobian_nonzeros);
  }
  const std::size_t most = static_cast<std::size_t>(std::max({d.jacobian_nonzeros, nnz_h, d.residual_jacobian_nonzeros}));
  if (s.scratch_keys.capacity() < most) s.scratch_keys.reserve(most);

  problem.bounds(s.x_lower, s.x_upper, s.g_lower, s.g_upper);
  if (std::string e = checkBounds("variable", s.x_lower, s.x_upper); !e.empty()) return e;
  if (std::string e = checkBounds("constraint", s.g_lower, s.g_upper); !e.empty()) return e;
  problem.jacobianStructure(s.jacobian_rows, s.jacobian_cols);
  if (std::string e = checkTriplets("Jacobian", s.jacobian_rows, s.jacobian_cols, m, n, false, s.scratch_keys);
      !e.empty())
    return e;
  if (nnz_h > 0) {
    problem.hessianStructure(s.hessian_rows, s.hessian_cols);
    if (std::string e = checkTriplets("Hessian", s.hessian_rows, s.hessian_cols, n, n, true, s.scratch_keys);
        !e.empty())
      return e;
  }
  if (d.residual_jacobian_nonzeros > 0) {
    problem.residualJacobianStructure(s.residual_rows, s.residual_cols);
    if (std::string e = checkTriplets("residual Jacobian", s.residual_rows, s.residual_cols, d.residuals, n, false,
                                      s.scratch_keys);
        !e.empty())
      return e;
  }
  return {};
}

std::string_view toString(NlpStatus status) {
  switch (status) {
    case NlpStatus::Solved: return "solved";
    case NlpStatus::MaxIterations: return "max-iterations";
    case NlpStatus::TimeLimit: return "time-limit";
    case NlpStatus::RealTimeIteration: return "real-time-iteration";
    case NlpStatus::Infeasible: return "infeasible";
    case NlpStatus::NumericalFailure: return "numerical-failure";
    case NlpStatus::InvalidInput: return "invalid-input";
    case NlpStatus::NotSolved: return "not-solved";
  }
  return "unknown";
}

namespace {

// Violation of lower <= v <= upper, absolute and divided by max(1, |violated bound|).
void violation(double v, double lower, double upper, double& absolute, double& relative) {
  double a = 0.0, scale = 1.0;
  if (!isInfiniteBound(lower) && v < lower) {
    a = lower - v;
    scale = std::max(1.0, std::abs(lower));
  } else if (!isInfiniteBound(upper) && v > upper) {
    a = v - upper;
    scale = std::max(1.0, std::abs(upper));
  }
  absolute = std::max(absolute, a);
  relative = std::max(relative, a / scale);
}

// |y| times the slack to the bound its sign points at; a multiplier on the side of an infinite
// bound goes to `wrong_side` (it makes the point dual infeasible, so it counts in stationarity).
void complementarity(double v, double lower, double upper, double y, double& compl_max, double& wrong_side) {
  if (y > 0.0) {
    if (isInfiniteBound(upper)) wrong_side = std::max(wrong_side, y);
    else compl_max = std::max(compl_max, y * std::abs(upper - v));
  } else if (y < 0.0) {
    if (isInfiniteBound(lower)) wrong_side = std::max(wrong_side, -y);
    else compl_max = std::max(compl_max, -y * std::abs(v - lower));
  }
}

}  // namespace

bool computeNlpResiduals(NlpProblem& problem, const NlpStructure& s, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& y_g, const Eigen::VectorXd& y_x, NlpResidualWork& work,
                         NlpResiduals& absolute, NlpResiduals& relative, double& objective) {
  const int n = s.n(), m = s.m();
  absolute = relative = NlpResiduals{};
  objective = std::numeric_limits<double>::quiet_NaN();
  if (x.size() != n || y_g.size() != m || y_x.size() != n) return false;
  if (work.gradient.size() != n) work.gradient.setZero(n);
  if (work.jty.size() != n) work.jty.setZero(n);
  if (work.g.size() != m) work.g.setZero(m);
  if (work.jacobian_values.size() != s.dimensions.jacobian_nonzeros)
    work.jacobian_values.setZero(s.dimensions.jacobian_nonzeros);
  if (!allFinite(x) || !allFinite(y_g) || !allFinite(y_x)) return true;  // residuals stay +inf
  double f = 0.0;
  if (!problem.cost(x, f) || !problem.costGradient(x, work.gradient) || !problem.constraints(x, work.g) ||
      !problem.jacobianValues(x, work.jacobian_values))
    return false;
  objective = f;
  if (!std::isfinite(f) || !allFinite(work.gradient) || !allFinite(work.g) || !allFinite(work.jacobian_values))
    return false;
  residualsFromValues(s, x, y_g, y_x, f, work.gradient, work.g, work.jacobian_values, work.jty, absolute, relative);
  return true;
}

void residualsFromValues(const NlpStructure& s, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g,
                         const Eigen::VectorXd& y_x, double f, const Eigen::VectorXd& gradient,
                         const Eigen::VectorXd& g, const Eigen::VectorXd& jacobian_values, Eigen::VectorXd& jty,
                         NlpResiduals& absolute, NlpResiduals& relative) {
  const int n = s.n(), m = s.m();
  absolute = relative = NlpResiduals{};
  if (!allFinite(x) || !allFinite(y_g) || !allFinite(y_x)) return;
  NlpResiduals a{0.0, 0.0, 0.0, 0.0}, r{0.0, 0.0, 0.0, 0.0};
  double wrong_side = 0.0, compl_max = 0.0;
  for (int i = 0; i < m; ++i) {
    violation(g(i), s.g_lower(i), s.g_upper(i), a.constraint_violation, r.constraint_violation);
    if (s.g_lower(i) != s.g_upper(i)) complementarity(g(i), s.g_lower(i), s.g_upper(i), y_g(i), compl_max, wrong_side);
  }
  for (int j = 0; j < n; ++j) {
    violation(x(j), s.x_lower(j), s.x_upper(j), a.bound_violation, r.bound_violation);
    if (s.x_lower(j) != s.x_upper(j)) complementarity(x(j), s.x_lower(j), s.x_upper(j), y_x(j), compl_max, wrong_side);
  }
  jty.setZero();
  for (Eigen::Index k = 0; k < jacobian_values.size(); ++k)
    jty(s.jacobian_cols(k)) += jacobian_values(k) * y_g(s.jacobian_rows(k));
  double stationarity = 0.0;
  for (int j = 0; j < n; ++j) stationarity = std::max(stationarity, std::abs(gradient(j) + jty(j) + y_x(j)));
  a.stationarity = std::max(stationarity, wrong_side);
  const double dual_scale =
      std::max({1.0, gradient.lpNorm<Eigen::Infinity>(), jty.lpNorm<Eigen::Infinity>(), y_x.lpNorm<Eigen::Infinity>()});
  r.stationarity = a.stationarity / dual_scale;
  a.complementarity = compl_max;
  r.complementarity = compl_max / std::max(1.0, std::abs(f));
  absolute = a;
  relative = r;
}

bool residualsPass(const NlpResiduals& relative, double tolerance, double constraint_violation_tolerance) {
  return relative.constraint_violation <= constraint_violation_tolerance &&
         relative.bound_violation <= constraint_violation_tolerance && relative.stationarity <= tolerance &&
         relative.complementarity <= tolerance;
}

void GaussNewtonHessian::build(int n, int nr, const Eigen::VectorXi& residual_rows, const Eigen::VectorXi& residual_cols,
                               const std::vector<unsigned char>* row_mask) {
  const Eigen::Index nnz = residual_rows.size();
  rows_.clear();
  cols_.clear();
  first_.clear();
  second_.clear();
  row_.clear();
  target_.clear();
  // Triplets grouped by residual (counting sort), then every pair within a residual row.
  std::vector<int> start(static_cast<std::size_t>(nr) + 1, 0), order(static_cast<std::size_t>(nnz));
  for (Eigen::Index k = 0; k < nnz; ++k) ++start[static_cast<std::size_t>(residual_rows(k)) + 1];
  for (int i = 0; i < nr; ++i) start[static_cast<std::size_t>(i) + 1] += start[static_cast<std::size_t>(i)];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (Eigen::Index k = 0; k < nnz; ++k)
    order[static_cast<std::size_t>(fill[static_cast<std::size_t>(residual_rows(k))]++)] = static_cast<int>(k);
  std::vector<std::int64_t> keys;
  for (int i = 0; i < nr; ++i) {
    if (row_mask != nullptr && (*row_mask)[static_cast<std::size_t>(i)] == 0) continue;
    for (int p = start[static_cast<std::size_t>(i)]; p < start[static_cast<std::size_t>(i) + 1]; ++p) {
      for (int q = start[static_cast<std::size_t>(i)]; q < start[static_cast<std::size_t>(i) + 1]; ++q) {
        const int a = order[static_cast<std::size_t>(p)], b = order[static_cast<std::size_t>(q)];
        const int ca = residual_cols(a), cb = residual_cols(b);
        if (ca < cb) continue;
        first_.push_back(a);
        second_.push_back(b);
        row_.push_back(i);
        keys.push_back(static_cast<std::int64_t>(ca) * n + cb);
      }
    }
  }
  // Unique (row, col) pairs in sorted order; each contribution points at its pair.
  std::vector<std::int64_t> unique_keys = keys;
  std::sort(unique_keys.begin(), unique_keys.end());
  unique_keys.erase(std::unique(unique_keys.begin(), unique_keys.end()), unique_keys.end());
  for (const std::int64_t key : unique_keys) {
    rows_.push_back(static_cast<int>(key / n));
    cols_.push_back(static_cast<int>(key % n));
  }
  target_.resize(keys.size());
  for (std::size_t c = 0; c < keys.size(); ++c)
    target_[c] = static_cast<int>(std::lower_bound(unique_keys.begin(), unique_keys.end(), keys[c]) - unique_keys.begin());
}

void GaussNewtonHessian::values(const Eigen::VectorXd& v, double scale, Eigen::Ref<Eigen::VectorXd> out,
                                const Eigen::VectorXd* row_weights) const {
  out.setZero();
  if (row_weights == nullptr) {
    for (std::size_t c = 0; c < target_.size(); ++c) out(target_[c]) += v(first_[c]) * v(second_[c]);
  } else {
    for (std::size_t c = 0; c < target_.size(); ++c)
      out(target_[c]) += (*row_weights)(row_[c]) * v(first_[c]) * v(second_[c]);
  }
  out *= scale;
}

}  // namespace telewalk::nlp
