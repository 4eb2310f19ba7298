#pragma once
// Generated QPs with known solutions (KKT constructed first) and whole-body-QP-shaped sequences.
// Header-only; used by tests/solvers and bench/solvers. Fixed-seed std::mt19937 only.
#include "solvers/qp_problem.hpp"

#include <cmath>
#include <random>

namespace telewalk::qp::testing {

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Eigen::MatrixXd randomMatrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols,
                                    double lo = -1.0, double hi = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = uniform(rng, lo, hi);
  return m;
}

inline Eigen::VectorXd randomVector(std::mt19937& rng, Eigen::Index n, double lo = -1.0, double hi = 1.0) {
  return randomMatrix(rng, n, 1, lo, hi);
}

struct KnownQpSpec {
  int n = 10;
  int m_eq = 3;             // equality rows
  int m_ineq = 6;           // inequality rows (two-sided or one-sided)
  double bounded_fraction = 0.8;  // variables with at least one bound
  double active_fraction = 0.4;   // inequality rows / bounds made active at x*
  int psd_rank = -1;        // -1: H positive definite; else H = M'M with M psd_rank x n
  int duplicate_rows = 0;   // copies of active rows appended (multiplier split between copies)
  int zero_rows = 0;        // zero rows with bounds containing 0
};

struct KnownQp {
  QpProblem problem;
  Eigen::VectorXd x, y_A, y_bounds;
  double objective = 0.0;
};

// Builds x*, the active set and multipliers first, then H, g, A and bounds so that KKT holds.
inline KnownQp makeKnownQp(std::mt19937& rng, const KnownQpSpec& s) {
  const int n = s.n;
  const int m = s.m_eq + s.m_ineq + s.duplicate_rows + s.zero_rows;
  const double inf = std::numeric_limits<double>::infinity();
  KnownQp k;
  QpProblem& p = k.problem;
  p.resize(n, m);
  if (s.psd_rank < 0) {
    const Eigen::MatrixXd M = randomMatrix(rng, n, n);
    p.H = M.transpose() * M + 0.5 * Eigen::MatrixXd::Identity(n, n);
  } else {
    const Eigen::MatrixXd M = randomMatrix(rng, s.psd_rank, n);
    p.H = M.transpose() * M;
  }
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  k.x = randomVector(rng, n);
  k.y_A = Eigen::VectorXd::Zero(m);
  k.y_bounds = Eigen::VectorXd::Zero(n);
  int row = 0;
  for (int i = 0; i < s.m_eq; ++i, ++row) {
    p.A.row(row) = randomVector(rng, n).transpose();
    const double b = p.A.row(row).dot(k.x);
    p.lbA(row) = b;
    p.ubA(row) = b;
    k.y_A(row) = uniform(rng, -2.0, 2.0);
  }
  for (int i = 0; i < s.m_ineq; ++i, ++row) {
    p.A.row(row) = randomVector(rng, n).transpose();
    const double v = p.A.row(row).dot(k.x);
    const double kind = uniform(rng, 0.0, 1.0);
    const bool two_sided = uniform(rng, 0.0, 1.0) < 0.5;
    if (kind < s.active_fraction / 2) {  // active upper
      p.ubA(row) = v;
      p.lbA(row) = two_sided ? v - uniform(rng, 0.5, 2.0) : -inf;
      k.y_A(row) = uniform(rng, 0.1, 2.0);
    } else if (kind < s.active_fraction) {  // active lower
      p.lbA(row) = v;
      p.ubA(row) = two_sided ? v + uniform(rng, 0.5, 2.0) : inf;
      k.y_A(row) = -uniform(rng, 0.1, 2.0);
    } else {  // inactive
      p.lbA(row) = two_sided || uniform(rng, 0.0, 1.0) < 0.5 ? v - uniform(rng, 0.1, 2.0) : -inf;
      p.ubA(row) = p.lbA(row) == -inf || two_sided ? v + uniform(rng, 0.1, 2.0) : inf;
    }
  }
  for (int j = 0; j < n; ++j) {
    if (uniform(rng, 0.0, 1.0) >= s.bounded_fraction) continue;
    const double kind = uniform(rng, 0.0, 1.0);
    if (kind < s.active_fraction / 2) {
      p.ub(j) = k.x(j);
      p.lb(j) = k.x(j) - uniform(rng, 0.5, 2.0);
      k.y_bounds(j) = uniform(rng, 0.1, 2.0);
    } else if (kind < s.active_fraction) {
      p.lb(j) = k.x(j);
      p.ub(j) = k.x(j) + uniform(rng, 0.5, 2.0);
      k.y_bounds(j) = -uniform(rng, 0.1, 2.0);
    } else {
      p.lb(j) = k.x(j) - uniform(rng, 0.1, 2.0);
      p.ub(j) = k.x(j) + uniform(rng, 0.1, 2.0);
    }
  }
  // Duplicates of active (or equality) rows: split the multiplier between the copies.
  for (int d = 0; d < s.duplicate_rows; ++d, ++row) {
    int src = -1;
    for (int tries = 0; tries < 100 && src < 0; ++tries) {
      const int c = std::uniform_int_distribution<int>(0, s.m_eq + s.m_ineq - 1)(rng);
      if (k.y_A(c) != 0.0) src = c;
    }
    if (src < 0) src = 0;
    p.A.row(row) = p.A.row(src);
    p.lbA(row) = p.lbA(src);
    p.ubA(row) = p.ubA(src);
    const double half = 0.5 * k.y_A(src);
    k.y_A(src) = half;
    k.y_A(row) = half;
  }
  for (int z = 0; z < s.zero_rows; ++z, ++row) {
    p.A.row(row).setZero();
    p.lbA(row) = -uniform(rng, 0.0, 1.0);
    p.ubA(row) = uniform(rng, 0.0, 1.0);
  }
  p.g = -(p.H * k.x + p.A.transpose() * k.y_A + k.y_bounds);
  k.objective = p.objective(k.x);
  return k;
}

// `p` with the rows `rows` (k x n) appended as lo <= rows x <= hi.
inline QpProblem withRows(const QpProblem& p, const Eigen::MatrixXd& rows, const Eigen::VectorXd& lo,
                          const Eigen::VectorXd& hi) {
  const Eigen::Index m = p.numConstraints();
  QpProblem q(p.numVariables(), m + rows.rows());
  q.H = p.H;
  q.g = p.g;
  q.A.topRows(m) = p.A;
  q.A.bottomRows(rows.rows()) = rows;
  q.lbA << p.lbA, lo;
  q.ubA << p.ubA, hi;
  q.lb = p.lb;
  q.ub = p.ub;
  return q;
}

// A known feasible problem made infeasible by a'x >= 1 and -a'x >= 0 (a random).
inline QpProblem makeContradictoryQp(std::mt19937& rng, const KnownQpSpec& spec) {
  const KnownQp k = makeKnownQp(rng, spec);
  const Eigen::VectorXd a = randomVector(rng, spec.n);
  Eigen::MatrixXd rows(2, spec.n);
  rows.row(0) = a.transpose();
  rows.row(1) = -a.transpose();
  const double inf = std::numeric_limits<double>::infinity();
  return withRows(k.problem, rows, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(inf, inf));
}

// Whole-body-QP-shaped sequence: n variables (6 free base + n-6 joints with box bounds [-1, 1]),
// 15 contact equalities C x = c, objective 1/2||J x - t||_W^2 + 1/2 reg ||x||^2 with J of rank n.
// step(k) drifts J (optionally), W, t and c smoothly so the active bounds change by a few per step.
struct WholeBodySequence {
  int n = 35;
  int m_eq = 15;
  bool drift_hessian = true;
  double drift = 0.01;  // per-step angular increment
  double target_scale = 1.0;  // scales the task targets t: larger -> more joints at their limits
  Eigen::MatrixXd J0, J1, C0, C1;
  Eigen::VectorXd t0, t1, c0, w;
  QpProblem problem;

  WholeBodySequence(std::mt19937& rng, int n_, int m_eq_, bool drift_hessian_)
      : n(n_), m_eq(m_eq_), drift_hessian(drift_hessian_) {
    J0 = randomMatrix(rng, n, n);
    J1 = 0.1 * randomMatrix(rng, n, n);
    C0 = randomMatrix(rng, m_eq, n);
    C1 = 0.05 * randomMatrix(rng, m_eq, n);
    t0 = randomVector(rng, n, -3.0, 3.0);
    t1 = randomVector(rng, n, -1.5, 1.5);
    c0 = randomVector(rng, m_eq, -0.5, 0.5);
    w = randomVector(rng, n, 0.5, 2.0);
    problem.resize(n, m_eq);
    for (int j = 6; j < n; ++j) {
      problem.lb(j) = -1.0;
      problem.ub(j) = 1.0;
    }
    step(0);
  }

  void step(int k) {
    const double s = std::sin(drift * k);
    const double c = std::cos(0.7 * drift * k);
    Eigen::MatrixXd J = J0;
    if (drift_hessian) J += s * J1;
    problem.H.noalias() = J.transpose() * w.asDiagonal() * J;
    problem.H.diagonal().array() += 1e-3;
    const Eigen::VectorXd t = target_scale * (t0 + s * t1 + c * t1.reverse());
    problem.g.noalias() = -(J.transpose() * w.asDiagonal() * t);
    problem.A = C0;
    if (drift_hessian) problem.A += s * C1;
    problem.lbA = c0 * (1.0 + 0.5 * c);
    problem.ubA = problem.lbA;
  }
};

}  // namespace telewalk::qp::testing
