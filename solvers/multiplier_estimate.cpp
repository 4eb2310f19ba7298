#include "solvers/multiplier_estimate.hpp"

#include <cmath>
#include <vector>

namespace telewalk::qp {

namespace {

// -1: lower active, +1: upper active, 2: equality, 0: inactive.
int activity(double v, double lo, double hi, double tol) {
  const bool lo_act = !isInfiniteBound(lo) && v <= lo + tol * std::max(1.0, std::abs(lo));
  const bool hi_act = !isInfiniteBound(hi) && v >= hi - tol * std::max(1.0, std::abs(hi));
  if (lo_act && hi_act) return 2;
  if (lo_act) return -1;
  if (hi_act) return 1;
  return 0;
}

}  // namespace

void estimateMultipliers(const QpProblem& p, const Eigen::VectorXd& x, double tol, Eigen::VectorXd& y_A,
                         Eigen::VectorXd& y_bounds) {
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  y_A.setZero(m);
  y_bounds.setZero(n);
  struct Entry { Eigen::Index index; bool row; int kind; };
  std::vector<Entry> entries;
  const Eigen::VectorXd ax = p.A * x;
  for (Eigen::Index i = 0; i < m; ++i) {
    const int k = activity(ax(i), p.lbA(i), p.ubA(i), tol);
    if (k != 0) entries.push_back({i, true, k});
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const int k = activity(x(j), p.lb(j), p.ub(j), tol);
    if (k != 0) entries.push_back({j, false, k});
  }
  const Eigen::VectorXd rhs = -(p.H * x + p.g);
  for (int pass = 0; pass < 2 && !entries.empty(); ++pass) {
    Eigen::MatrixXd M(n, static_cast<Eigen::Index>(entries.size()));
    for (std::size_t c = 0; c < entries.size(); ++c) {
      const auto col = static_cast<Eigen::Index>(c);
      if (entries[c].row) {
        M.col(col) = p.A.row(entries[c].index).transpose();
      } else {
        M.col(col).setZero();
        M(entries[c].index, col) = 1.0;
      }
    }
    const Eigen::VectorXd y = M.completeOrthogonalDecomposition().solve(rhs);
    std::vector<Entry> kept;
    y_A.setZero();
    y_bounds.setZero();
    for (std::size_t c = 0; c < entries.size(); ++c) {
      const double v = y(static_cast<Eigen::Index>(c));
      const int k = entries[c].kind;
      const bool ok = k == 2 || (k == 1 && v >= 0.0) || (k == -1 && v <= 0.0);
      if (!ok) continue;
      kept.push_back(entries[c]);
      (entries[c].row ? y_A : y_bounds)(entries[c].index) = v;
    }
    if (kept.size() == entries.size()) break;
    entries.swap(kept);
  }
}

}  // namespace telewalk::qp
