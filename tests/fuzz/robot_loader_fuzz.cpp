// libFuzzer target: the robot TOML + its URDF (RobotDescription::load, RobotModel::fromUrdfString).
// Input: the TOML text, a NUL byte, then the URDF text (written next to it as robot.urdf, the name the
// seeds' TOML uses). Bad input must end as a ConfigError or a ModelError; anything else (another
// exception, a crash, a leak, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/robot_model.hpp"

namespace {
const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("telewalk_fuzz_robot_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto cut = input.find('\0');
  const std::string toml = input.substr(0, cut);
  const std::string urdf = cut == std::string::npos ? std::string() : input.substr(cut + 1);
  try {
    (void)telewalk::model::RobotModel::fromUrdfString(urdf, {}, "fuzz.urdf");
  } catch (const telewalk::model::ModelError&) {
  }
  {
    std::ofstream(workDir() / "robot.toml", std::ios::binary) << toml;
    std::ofstream(workDir() / "robot.urdf", std::ios::binary) << urdf;
  }
  try {
    (void)telewalk::model::RobotDescription::load(workDir() / "robot.toml");
  } catch (const telewalk::io::ConfigError&) {
  } catch (const telewalk::model::ModelError&) {
  }
  return 0;
}
