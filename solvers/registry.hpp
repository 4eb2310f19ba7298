#pragma once
/// @file registry.hpp
/// Backends by name. The table lives in registry.cpp (one line per backend), so callers never
/// change when a backend is added, and static linking keeps every backend.

#include "solvers/qp_solver.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::qp {

/// Creates the backend called `name` ("active-set", "ipopt", "nlopt-slsqp", "ceres") with options
/// built by its Options::fromSettings(settings).
/// @throws std::invalid_argument for an unknown name (the message lists the known names) or invalid
///         settings (the message names key, value and bound).
std::unique_ptr<QpSolver> makeSolver(std::string_view name, const SolverSettings& settings = {});

/// The registered names, in registration order.
std::vector<std::string> registeredSolvers();

}  // namespace telewalk::qp
