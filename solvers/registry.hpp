#pragma once
/// @file registry.hpp
/// Backends by name. The built-in table lives in registry.cpp (one line per backend), so callers never
/// change when a backend is added, and static linking keeps every backend. A backend from outside the
/// project joins with registerSolver() at start-up (an explicit call, not a static object, so that a
/// static library cannot drop it); from then on makeSolver(), `[solver] name` and `--solver` find it.

#include "solvers/qp_solver.hpp"

#include <functional>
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

/// The registered names: the built-in ones, then those added by registerSolver(), in that order.
std::vector<std::string> registeredSolvers();

/// Makes a backend from its settings; throws std::invalid_argument on settings it does not accept.
using SolverFactory = std::function<std::unique_ptr<QpSolver>(const SolverSettings&)>;

/// Adds a backend under `name` (non-empty: letters, digits, '-', '_'). Thread-safe.
/// @throws std::invalid_argument when the name is malformed or already taken (built-in or added).
void registerSolver(std::string_view name, SolverFactory factory);

}  // namespace telewalk::qp
