// libFuzzer target: the log reader of `view --replay` (apps/view_log.hpp: readLog, then the frames
// through the iCub's kinematics) on arbitrary bytes as a .mat file. Whatever the bytes: BadLog, or a
// log whose every frame was built without reading outside a signal.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "apps/view_log.hpp"
#include "io/config.hpp"
#include "model/robot_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const telewalk::model::RobotDescription robot = telewalk::model::RobotDescription::load(TELEWALK_ICUB_TOML);
  static const std::string path = "/tmp/telewalk_view_log_fuzz_" + std::to_string(::getpid()) + ".mat";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const telewalk::apps::Log log = telewalk::apps::readLog(path);
    const auto frames = telewalk::apps::framesFromLog(log, robot);
    if (frames.size() != static_cast<std::size_t>(log.samples)) std::abort();
  } catch (const telewalk::apps::BadLog&) {
  }
  return 0;
}
