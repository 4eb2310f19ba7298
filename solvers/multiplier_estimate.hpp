#pragma once
/// @file multiplier_estimate.hpp
/// Multiplier recovery for backends that return only x (NLopt) or only approximate multipliers
/// (Ceres). Used so that every backend's residuals are computed the same, honest way.

#include "solvers/qp_problem.hpp"

namespace telewalk::qp {

/// Given x, treats a row/bound as active when it is within active_tolerance * max(1, |bound|) of
/// that bound, solves min ||H x + g + A_act' y + y_act||_2 (complete orthogonal decomposition),
/// zeroes multipliers of the wrong sign (y >= 0 at an upper bound, <= 0 at a lower bound, free at an
/// equality) and solves again without them. Inactive constraints get 0. Allocates (not for the
/// real-time path). [out] y_A (m), y_bounds (n).
void estimateMultipliers(const QpProblem& problem, const Eigen::VectorXd& x, double active_tolerance,
                         Eigen::VectorXd& y_A, Eigen::VectorXd& y_bounds);

}  // namespace telewalk::qp
