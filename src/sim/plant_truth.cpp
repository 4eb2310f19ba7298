#include "sim/plant_truth.hpp"

#include <fmt/format.h>

#include "io/config.hpp"

namespace telewalk::sim {

int pushBody(const PushOptions& p, const model::RobotDescription& robot) {
  if (p.body.empty()) return 0;
  const int frame = robot.model.findFrame(p.body);
  if (frame < 0)
    throw io::ConfigError(p.body_file, p.body_line, p.body_line > 0 ? 1 : 0, "plant.pushes." + p.name + ".body",
                          fmt::format("'{}' is not a link of robot '{}'", p.body, robot.name));
  return robot.model.frame(frame).body;
}

}  // namespace telewalk::sim
