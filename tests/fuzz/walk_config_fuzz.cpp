// libFuzzer target: the walk configuration's controller tables (WalkingControllerOptions::fromConfig:
// [walking], [planner], [feet], [dcm], [dcm_controller], [zmp_com_controller], [dcm_mpc],
// [whole_body_qp], [walking_controller]) and the [solver] table. Bad input must end as a ConfigError
// (or std::invalid_argument for solver settings, which the tool reports as bad input).
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "model/robot_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The config is shared by robots and read against one: loaded once, outside the fuzzed input.
  static const telewalk::model::RobotDescription robot = telewalk::model::RobotDescription::load(TELEWALK_ICUB_TOML);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const telewalk::io::ConfigFile file = telewalk::io::ConfigFile::parse(text, "walk.toml");
    const telewalk::io::ConfigTable root = file.root();
    (void)telewalk::control::WalkingControllerOptions::fromConfig(root, robot);
    if (root.has("solver")) (void)telewalk::control::makeSolverFromConfig(root.table("solver"));
  } catch (const telewalk::io::ConfigError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
