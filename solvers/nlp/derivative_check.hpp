#pragma once
/// @file derivative_check.hpp
/// Central-difference check of a problem's hand-written derivatives, for tests of any NlpProblem (the
/// MPC's blocks included): the cost gradient, the constraint Jacobian (entries outside the declared
/// sparsity too), the Hessian of the Lagrangian (at given or fixed pseudo-random multipliers), and the
/// Gauss-Newton form (residual Jacobian, and f == 1/2 ||r||^2). Step h_j = eps^(1/3) max(1, |x_j|);
/// an entry's error is |analytic - central difference| / max(1, |central difference|). Allocates.

#include "solvers/nlp/nlp_problem.hpp"

#include <string>

namespace telewalk::nlp {

/// One entry (the worst of its kind): row -1 when the kind was not checked or had no entries.
struct DerivativeEntryError {
  int row = -1, col = -1;
  double analytic = 0.0, finite_difference = 0.0, error = 0.0;
  bool declared = true;  ///< false: the entry is outside the declared sparsity (analytic 0)
};

struct DerivativeCheckReport {
  DerivativeEntryError gradient;           ///< row 0, col j
  DerivativeEntryError jacobian;           ///< dg_row / dx_col
  DerivativeEntryError hessian;            ///< lower triangle of the Lagrangian's Hessian (Exact only)
  DerivativeEntryError residual_jacobian;  ///< dr_row / dx_col (Gauss-Newton form only)
  double gauss_newton_cost_error = 0.0;    ///< |f - 1/2 ||r||^2| / max(1, |f|)
  bool passed = false;                     ///< every error <= rel_tol
  std::string message;                     ///< names the worst entry of each kind that failed
};

/// Checks the derivatives of `problem` at x. [in] y_g: multipliers for the Hessian (nullptr: fixed
/// pseudo-random values in [-1, 1]). @throws std::invalid_argument when the problem's structure is
/// invalid (readStructure's reason), x has the wrong size, or an evaluation fails.
DerivativeCheckReport checkDerivatives(NlpProblem& problem, const Eigen::VectorXd& x, double rel_tol,
                                       const Eigen::VectorXd* y_g = nullptr);

}  // namespace telewalk::nlp
