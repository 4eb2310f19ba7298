#pragma once
// The command-line options that secure the robot protocol from the controller's side (`walk`,
// `robot`: --connect ...), and their checks before any work: a bad key is bad input (exit 2).
#include <CLI/CLI.hpp>

#include "runtime/robot_connection.hpp"

namespace telewalk::apps {

/// --connect-server-key Z85 and --connect-key-file FILE into `connection`.
void addConnectionKeyOptions(CLI::App& command, runtime::RobotConnection& connection);
/// Throws std::invalid_argument naming the option when a key is malformed or given without --connect.
void checkConnectionKeys(const runtime::RobotConnection& connection);

}  // namespace telewalk::apps
