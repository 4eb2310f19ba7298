#include "solvers/qp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace telewalk::qp {

void QpProblem::resize(Eigen::Index n, Eigen::Index m) {
  const double inf = std::numeric_limits<double>::infinity();
  H.setZero(n, n);
  g.setZero(n);
  A.setZero(m, n);
  lbA.setConstant(m, -inf);
  ubA.setConstant(m, inf);
  lb.setConstant(n, -inf);
  ub.setConstant(n, inf);
}

namespace {

std::string sizeError(const char* field, Eigen::Index expected_rows, Eigen::Index expected_cols,
                      Eigen::Index rows, Eigen::Index cols) {
  return std::string(field) + ": expected " + std::to_string(expected_rows) + " x " +
         std::to_string(expected_cols) + ", got " + std::to_string(rows) + " x " +
         std::to_string(cols);
}

std::string at(const char* field, Eigen::Index i) {
  return std::string(field) + "(" + std::to_string(i) + ")";
}

std::string at(const char* field, Eigen::Index i, Eigen::Index j) {
  return std::string(field) + "(" + std::to_string(i) + "," + std::to_string(j) + ")";
}

std::string num(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

// True if every entry is finite: x * 0 is 0 for a finite x and NaN for NaN or +-Inf, so the sum is
// 0 exactly when all are finite (no overflow possible). One vectorized pass (Eigen's packet sum).
bool allFiniteFast(const double* p, Eigen::Index size) {
  return size == 0 || (Eigen::Map<const Eigen::ArrayXd>(p, size) * 0.0).sum() == 0.0;
}

bool allFiniteFast(const Eigen::MatrixXd& m) { return allFiniteFast(m.data(), m.size()); }
bool allFiniteFast(const Eigen::VectorXd& v) { return allFiniteFast(v.data(), v.size()); }

}  // namespace

std::string QpProblem::validate(bool check_hessian, bool check_constraint_matrix) const {
  const Eigen::Index n = g.size();
  const Eigen::Index m = A.rows();
  if (H.rows() != n || H.cols() != n) return sizeError("H", n, n, H.rows(), H.cols());
  if (A.cols() != n && m > 0) return sizeError("A", m, n, A.rows(), A.cols());
  if (lbA.size() != m) return sizeError("lbA", m, 1, lbA.size(), 1);
  if (ubA.size() != m) return sizeError("ubA", m, 1, ubA.size(), 1);
  if (lb.size() != n) return sizeError("lb", n, 1, lb.size(), 1);
  if (ub.size() != n) return sizeError("ub", n, 1, ub.size(), 1);
  // Vectorized checks first (this runs on every solve); the element is located only on failure.
  if (!allFiniteFast(g) || (check_hessian && !allFiniteFast(H))) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!std::isfinite(g(j))) return at("g", j) + " is not finite (" + num(g(j)) + ")";
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!std::isfinite(H(i, j))) return at("H", i, j) + " is not finite (" + num(H(i, j)) + ")";
      }
    }
  }
  if (check_constraint_matrix && !allFiniteFast(A)) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!std::isfinite(A(i, j))) return at("A", i, j) + " is not finite (" + num(A(i, j)) + ")";
      }
    }
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (std::isnan(lbA(i)) || std::isnan(ubA(i))) return at("lbA/ubA", i) + " is NaN";
    if (lbA(i) > ubA(i)) {
      return at("lbA", i) + " = " + num(lbA(i)) + " > " + at("ubA", i) + " = " + num(ubA(i));
    }
    if (lbA(i) >= kInfinity) return at("lbA", i) + " = +inf: the row can never hold";
    if (ubA(i) <= -kInfinity) return at("ubA", i) + " = -inf: the row can never hold";
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isnan(lb(j)) || std::isnan(ub(j))) return at("lb/ub", j) + " is NaN";
    if (lb(j) > ub(j)) return at("lb", j) + " = " + num(lb(j)) + " > " + at("ub", j) + " = " + num(ub(j));
    if (lb(j) >= kInfinity) return at("lb", j) + " = +inf: the bound can never hold";
    if (ub(j) <= -kInfinity) return at("ub", j) + " = -inf: the bound can never hold";
  }
  for (Eigen::Index j = 0; j < n && check_hessian; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (H(i, j) == H(j, i)) continue;  // the common case: exactly symmetric
      const double scale = 1.0 + std::max(std::abs(H(i, j)), std::abs(H(j, i)));
      if (std::abs(H(i, j) - H(j, i)) > 1e-9 * scale) {
        return "H is not symmetric: " + at("H", i, j) + " = " + num(H(i, j)) + " but " +
               at("H", j, i) + " = " + num(H(j, i));
      }
    }
  }
  return {};
}

double QpProblem::objective(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  // 1/2 x'Hx without a temporary: sum_j x_j (H.col(j) . x).
  double quad = 0.0;
  for (Eigen::Index j = 0; j < x.size(); ++j) quad += x(j) * H.col(j).dot(x);
  return 0.5 * quad + g.dot(x);
}

std::string_view toString(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "solved";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::DualInfeasible: return "dual-infeasible";
    case QpStatus::IterationLimit: return "iteration-limit";
    case QpStatus::TimeLimit: return "time-limit";
    case QpStatus::NumericalFailure: return "numerical-failure";
    case QpStatus::InvalidInput: return "invalid-input";
    case QpStatus::NotSolved: return "not-solved";
  }
  return "unknown";
}

namespace {

// ub*max(y,0) + lb*min(y,0) with inf*0 = 0; returns +inf if a nonzero multiplier sits on an
// infinite bound.
double supportTerm(double y, double lo, double hi) {
  if (y > 0.0) return isInfiniteBound(hi) ? std::numeric_limits<double>::infinity() : hi * y;
  if (y < 0.0) return isInfiniteBound(lo) ? std::numeric_limits<double>::infinity() : lo * y;
  return 0.0;
}

// The part of y on the side of an infinite bound: no such multiplier exists in the dual, so it is
// dual infeasibility (counted in the dual residual), and the support uses the rest of y.
double wrongSide(double y, double lo, double hi) {
  if (y > 0.0 && isInfiniteBound(hi)) return y;
  if (y < 0.0 && isInfiniteBound(lo)) return y;
  return 0.0;
}

}  // namespace

void computeResiduals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& y_A,
                      const Eigen::Ref<const Eigen::VectorXd>& y_bounds, QpResiduals& absolute,
                      QpResiduals& relative, double& objective, Eigen::VectorXd* ax_ws,
                      Eigen::VectorXd* aty_ws) {
  const Eigen::Index n = x.size();
  const Eigen::Index m = p.A.rows();
  const double inf = std::numeric_limits<double>::infinity();
  // std::max drops NaN and supportTerm maps it to 0: non-finite iterates are refused up front.
  if (!x.allFinite() || !y_A.allFinite() || !y_bounds.allFinite()) {
    absolute = relative = QpResiduals{inf, inf, inf};
    objective = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double primal = 0.0, primal_rel = 0.0, dual = 0.0, quad = 0.0, support = 0.0;
  double dual_scale = 0.0, support_scale = 0.0, sign_violation = 0.0;
  // A violation relative to its own row: the bound it violates and the roundoff scale of a'x (asked
  // for only when there is a violation).
  auto check = [&](double v, double lo, double hi, auto&& roundoff_scale) {
    double viol = 0.0, bound = 0.0;
    if (!isInfiniteBound(lo) && lo - v > viol) { viol = lo - v; bound = lo; }
    if (!isInfiniteBound(hi) && v - hi > viol) { viol = v - hi; bound = hi; }
    if (viol > 0.0) {
      primal = std::max(primal, viol);
      primal_rel = std::max(primal_rel, viol / std::max({1.0, std::abs(bound), roundoff_scale()}));
    }
  };
  const bool sweep = ax_ws != nullptr && ax_ws->size() == m;
  if (sweep && m > 0) ax_ws->noalias() = p.A * x;
  // A'y over the rows with a nonzero multiplier (exact: the others add zeros).
  const bool sparse_aty = aty_ws != nullptr && aty_ws->size() == n;
  if (sparse_aty) {
    aty_ws->setZero();
    for (Eigen::Index i = 0; i < m; ++i) {
      const double y = y_A(i);
      if (y != 0.0) aty_ws->noalias() += y * p.A.row(i).transpose();
    }
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const double ax = sweep ? (*ax_ws)(i) : p.A.row(i).dot(x);
    check(ax, p.lbA(i), p.ubA(i), [&] { return p.A.row(i).cwiseProduct(x.transpose()).cwiseAbs().sum(); });
    const double wrong = wrongSide(y_A(i), p.lbA(i), p.ubA(i));
    sign_violation = std::max(sign_violation, std::abs(wrong));
    const double t = supportTerm(y_A(i) - wrong, p.lbA(i), p.ubA(i));
    support += t;
    support_scale += std::abs(t);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    check(x(j), p.lb(j), p.ub(j), [] { return 0.0; });
    const double wrong = wrongSide(y_bounds(j), p.lb(j), p.ub(j));
    sign_violation = std::max(sign_violation, std::abs(wrong));
    const double t = supportTerm(y_bounds(j) - wrong, p.lb(j), p.ub(j));
    support += t;
    support_scale += std::abs(t);
    // Row j of H x + g + A'y + y_b (H symmetric: row j == column j).
    const double hx = p.H.col(j).dot(x);
    quad += x(j) * hx;
    const double aty = sparse_aty ? (*aty_ws)(j) : (m > 0 ? p.A.col(j).dot(y_A) : 0.0);
    dual = std::max(dual, std::abs(hx + p.g(j) + aty + y_bounds(j)));
    dual_scale = std::max({dual_scale, std::abs(hx), std::abs(p.g(j)), std::abs(aty), std::abs(y_bounds(j))});
  }
  const double linear = p.g.dot(x);
  absolute.primal = primal;
  absolute.dual = std::max(dual, sign_violation);
  absolute.gap = std::abs(quad + linear + support);
  if (std::isnan(absolute.gap)) absolute.gap = inf;
  relative.primal = primal_rel;
  relative.dual = absolute.dual / std::max(1.0, dual_scale);
  relative.gap = absolute.gap / std::max({1.0, std::abs(quad), std::abs(linear), support_scale});
  objective = 0.5 * quad + linear;
}

QpResiduals computeResiduals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& y_A,
                             const Eigen::Ref<const Eigen::VectorXd>& y_bounds) {
  QpResiduals absolute, relative;
  double objective = 0.0;
  computeResiduals(p, x, y_A, y_bounds, absolute, relative, objective);
  return absolute;
}

bool verifyInfeasibilityCertificate(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& y_A,
                                    const Eigen::Ref<const Eigen::VectorXd>& y_bounds, double tolerance,
                                    double* residual, double* support_out) {
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  double ymax = 0.0;
  if (y_A.size() == m && m > 0) ymax = y_A.cwiseAbs().maxCoeff();
  if (y_bounds.size() == n && n > 0) ymax = std::max(ymax, y_bounds.cwiseAbs().maxCoeff());
  if (!(ymax > 0.0) || !std::isfinite(ymax) || y_A.size() != m || y_bounds.size() != n) {
    if (residual != nullptr) *residual = std::numeric_limits<double>::infinity();
    if (support_out != nullptr) *support_out = std::numeric_limits<double>::infinity();
    return false;
  }
  const double s = 1.0 / ymax;
  double worst = 0.0, scale = 1.0, support = 0.0, support_scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double aty = 0.0, aty_abs = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      aty += p.A(i, j) * (s * y_A(i));
      aty_abs += std::abs(p.A(i, j) * s * y_A(i));
    }
    worst = std::max(worst, std::abs(aty + s * y_bounds(j)));
    scale = std::max(scale, aty_abs);
    const double t = supportTerm(s * y_bounds(j), p.lb(j), p.ub(j));
    support += t;
    support_scale += std::abs(t);
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const double t = supportTerm(s * y_A(i), p.lbA(i), p.ubA(i));
    support += t;
    support_scale += std::abs(t);
  }
  if (residual != nullptr) *residual = worst;
  if (support_out != nullptr) *support_out = support;
  return worst <= tolerance * scale && support <= -tolerance * support_scale;
}

}  // namespace telewalk::qp
