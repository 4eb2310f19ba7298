#pragma once
// A `telewalk walk --log` file as the view replays it: the signals of the .mat log, checked (finite,
// never decreasing time; every signal one row per sample; the base pose and joints the frames need),
// and the view's frames from it. Bad logs throw BadLog (the view answers exit 2).
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/view_server.hpp"
#include "model/robot_description.hpp"

namespace telewalk::apps {

class BadLog : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Signals of a .mat log, each row-major samples x width.
struct Log {
  int samples = 0;
  std::map<std::string, std::pair<int, std::vector<double>>> signals;  // name -> (width, data)
  const double* row(const std::string& name, int k, int min_width) const {
    const auto it = signals.find(name);
    if (it == signals.end() || it->second.first < min_width) return nullptr;
    return it->second.second.data() + static_cast<std::size_t>(k) * it->second.first;
  }
};

/// Reads and checks a log; throws BadLog naming the file and what is wrong.
Log readLog(const std::filesystem::path& path);

/// The log's `meta_*` text variables (robot, solver, config, ...; docs/log_schema.md), each within 1 MiB.
/// Throws BadLog when the file is not a .mat file.
std::map<std::string, std::string> readLogMetadata(const std::filesystem::path& path);

/// The robot that drew a log: the description the log names (meta_robot_toml) unless `robot_option`
/// gives one, checked against the log's robot name, joint names and SHA-256 of the TOML and URDF.
/// Another robot's description (name or joints differ) throws BadLog; an edited description of the
/// same robot (hash differs), or a log from before the hashes were recorded, adds a warning.
struct LogRobot {
  model::RobotDescription description;
  std::string source;                 ///< "from the log" or "--robot"
  std::vector<std::string> warnings;
};
LogRobot loadLogRobot(const std::filesystem::path& log_path, const std::map<std::string, std::string>& metadata,
                      const std::string& robot_option);
/// One view frame per sample, with the planned and executed footsteps (through `robot`'s kinematics).
std::vector<io::ViewFrame> framesFromLog(const Log& log, const model::RobotDescription& robot);

}  // namespace telewalk::apps
