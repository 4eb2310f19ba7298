#include "solvers/nlp/derivative_check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace telewalk::nlp {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("checkDerivatives: ") + what);
}

// Keeps the worst entry of one kind.
void compare(DerivativeEntryError& worst, int row, int col, double analytic, double fd, bool declared) {
  const double error = std::abs(analytic - fd) / std::max(1.0, std::abs(fd));
  if (worst.row < 0 || error > worst.error) worst = {row, col, analytic, fd, error, declared};
}

void describe(std::string& message, const char* kind, const DerivativeEntryError& e, double tol) {
  if (e.row < 0 || e.error <= tol) return;
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), "%sworst %s entry (%d, %d): analytic %.9g, central difference %.9g, error %.3g%s",
                message.empty() ? "" : "; ", kind, e.row, e.col, e.analytic, e.finite_difference, e.error,
                e.declared ? "" : " (not in the declared sparsity)");
  message += buffer;
}

Eigen::MatrixXd denseFromTriplets(const Eigen::VectorXi& rows, const Eigen::VectorXi& cols, const Eigen::VectorXd& v,
                                  int r, int c) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(r, c);
  for (Eigen::Index k = 0; k < v.size(); ++k) M(rows(k), cols(k)) = v(k);
  return M;
}

}  // namespace

DerivativeCheckReport checkDerivatives(NlpProblem& problem, const Eigen::VectorXd& x, double rel_tol,
                                       const Eigen::VectorXd* y_given) {
  NlpStructure s;
  const std::string reason = readStructure(problem, s);
  require(reason.empty(), reason.c_str());
  const int n = s.n(), m = s.m();
  require(x.size() == n && x.allFinite(), "x has the wrong size or a NaN/Inf entry");
  Eigen::VectorXd y(m);
  if (y_given != nullptr) {
    require(y_given->size() == m, "y_g has the wrong size");
    y = *y_given;
  } else {
    std::uint32_t state = 12345u;  // fixed LCG: the same multipliers on every run
    for (int i = 0; i < m; ++i) {
      state = state * 1664525u + 1013904223u;
      y(i) = 2.0 * (state >> 8) / 16777216.0 - 1.0;
    }
  }
  const auto h_of = [&](int j) { return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x(j))); };
  const auto f_at = [&](const Eigen::VectorXd& p) {
    double f = 0.0;
    require(problem.cost(p, f), "cost evaluation failed");
    return f;
  };
  const auto g_at = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd g(m);
    require(problem.constraints(p, g), "constraint evaluation failed");
    return g;
  };
  const auto jacobian_at = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd v(s.dimensions.jacobian_nonzeros);
    require(problem.jacobianValues(p, v), "Jacobian evaluation failed");
    return denseFromTriplets(s.jacobian_rows, s.jacobian_cols, v, m, n);
  };
  const auto lagrangian_gradient_at = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd gradient(n);
    require(problem.costGradient(p, gradient), "gradient evaluation failed");
    return Eigen::VectorXd(gradient + jacobian_at(p).transpose() * y);
  };

  DerivativeCheckReport report;
  Eigen::VectorXd gradient(n);
  require(problem.costGradient(x, gradient), "gradient evaluation failed");
  const Eigen::MatrixXd J = jacobian_at(x);
  Eigen::MatrixXd declared_j = Eigen::MatrixXd::Zero(m, n);
  for (Eigen::Index k = 0; k < s.jacobian_rows.size(); ++k) declared_j(s.jacobian_rows(k), s.jacobian_cols(k)) = 1.0;
  Eigen::MatrixXd H, declared_h;
  if (s.hasExactHessian()) {
    Eigen::VectorXd v(s.dimensions.hessian_nonzeros);
    require(problem.hessianValues(x, 1.0, y, v), "Hessian evaluation failed");
    H = denseFromTriplets(s.hessian_rows, s.hessian_cols, v, n, n);
    declared_h = denseFromTriplets(s.hessian_rows, s.hessian_cols, Eigen::VectorXd::Ones(v.size()), n, n);
  }
  const int nr = s.dimensions.residuals;
  Eigen::MatrixXd Jr, declared_r;
  if (s.hasGaussNewton()) {
    Eigen::VectorXd v(s.dimensions.residual_jacobian_nonzeros), r(nr);
    require(problem.residualJacobianValues(x, v), "residual Jacobian evaluation failed");
    require(problem.residuals(x, r), "residual evaluation failed");
    Jr = denseFromTriplets(s.residual_rows, s.residual_cols, v, nr, n);
    declared_r = denseFromTriplets(s.residual_rows, s.residual_cols, Eigen::VectorXd::Ones(v.size()), nr, n);
    const double f = f_at(x);
    report.gauss_newton_cost_error = std::abs(f - 0.5 * r.squaredNorm()) / std::max(1.0, std::abs(f));
  }

  Eigen::VectorXd plus = x, minus = x;
  for (int j = 0; j < n; ++j) {
    const double h = h_of(j);
    plus(j) = x(j) + h;
    minus(j) = x(j) - h;
    const double two_h = plus(j) - minus(j);  // the step as represented
    compare(report.gradient, 0, j, gradient(j), (f_at(plus) - f_at(minus)) / two_h, true);
    const Eigen::VectorXd dg = (g_at(plus) - g_at(minus)) / two_h;
    for (int i = 0; i < m; ++i) compare(report.jacobian, i, j, J(i, j), dg(i), declared_j(i, j) != 0.0 || dg(i) == 0.0);
    if (s.hasExactHessian()) {
      const Eigen::VectorXd dl = (lagrangian_gradient_at(plus) - lagrangian_gradient_at(minus)) / two_h;
      for (int i = j; i < n; ++i) compare(report.hessian, i, j, H(i, j), dl(i), declared_h(i, j) != 0.0 || dl(i) == 0.0);
    }
    if (s.hasGaussNewton()) {
      Eigen::VectorXd rp(nr), rm(nr);
      require(problem.residuals(plus, rp) && problem.residuals(minus, rm), "residual evaluation failed");
      const Eigen::VectorXd dr = (rp - rm) / two_h;
      for (int i = 0; i < nr; ++i)
        compare(report.residual_jacobian, i, j, Jr(i, j), dr(i), declared_r(i, j) != 0.0 || dr(i) == 0.0);
    }
    plus(j) = minus(j) = x(j);
  }
  describe(report.message, "gradient", report.gradient, rel_tol);
  describe(report.message, "Jacobian", report.jacobian, rel_tol);
  describe(report.message, "Hessian", report.hessian, rel_tol);
  describe(report.message, "residual Jacobian", report.residual_jacobian, rel_tol);
  if (report.gauss_newton_cost_error > rel_tol) {
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "%scost differs from 1/2 ||r||^2 by %.3g (relative)",
                  report.message.empty() ? "" : "; ", report.gauss_newton_cost_error);
    report.message += buffer;
  }
  report.passed = report.message.empty();
  if (report.passed) report.message = "all derivatives agree with central differences";
  return report;
}

}  // namespace telewalk::nlp
