#pragma once
// TOML -> QP backend. A [solver] table names the backend and holds one sub-table of settings per
// backend:
//   [solver]
//   name = "active-set"
//   [solver.active-set]
//   max_iterations = 200
// Errors (unknown backend, unknown key, wrong type or range) are io::ConfigErrors at the offending key.
#include <memory>
#include <string>

#include "solvers/qp_solver.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// Converts a TOML table of scalars to solver settings (arrays and sub-tables are ConfigErrors).
qp::SolverSettings solverSettingsFromConfig(const io::ConfigTable& table);

/// Builds the backend named by `name_override` (if not empty) or by table.name, with the settings of
/// table.<name> if present. An unknown `name_override` is blamed on `override_option`, the command-line
/// option that gave it (the file's name key is not at fault).
std::unique_ptr<qp::QpSolver> makeSolverFromConfig(const io::ConfigTable& table, const std::string& name_override = "",
                                                   const std::string& override_option = "--solver");

}  // namespace telewalk::control
