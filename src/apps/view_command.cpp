// telewalk view --replay LOG.mat [--port P]: the browser 3D view (src/apps/view, three.js + urdf-loader)
// playing a `telewalk walk --log` file in real time, looping, until Ctrl-C or --duration. The live
// view of a running walk uses the same io::ViewServer, fed by the walk loop.
#include <fmt/format.h>
#include <matio.h>

#include <Eigen/Geometry>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/view_log.hpp"
#include "runtime/assets.hpp"
#include "runtime/live_view.hpp"  // compiled here too, so that the live hook always builds
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "io/view_server.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};
extern "C" void onViewSignal(int) { g_interrupted = true; }

struct ViewOptions {
  std::string replay, robot, host = "127.0.0.1";  // robot: empty = the one the log names
  int port = 8080;
  double speed = 1.0, duration = 0.0;
  bool once = false;
  bool json = false;
};

int runView(const ViewOptions& o) {
  if (!std::isfinite(o.duration) || o.duration < 0) {  // -1 used to serve forever
    reportError("view",
                fmt::format("--duration {}: expected a finite number of seconds >= 0 (0: until Ctrl-C)", o.duration));
    return 2;
  }
  const auto web_root = findSourceTreeFile("src/apps/view/index.html");
  if (!web_root) {
    reportError("view", "cannot find src/apps/view/index.html next to the executable or in the source tree");
    return 1;
  }
  Log log;
  std::optional<LogRobot> log_robot;
  try {
    log = readLog(o.replay);
    log_robot.emplace(loadLogRobot(o.replay, readLogMetadata(o.replay), o.robot.empty() ? "" : resolveInputPath(o.robot).string()));
  } catch (const BadLog& e) {
    reportError("view", e);
    return 2;
  }
  for (const std::string& w : log_robot->warnings) fmt::print(stderr, "telewalk view: warning: {}\n", w);
  const model::RobotDescription& robot = log_robot->description;
  std::vector<std::string> names;
  for (int j = 0; j < robot.model.nJoints(); ++j) names.push_back(robot.model.joint(j).name);
  const std::vector<io::ViewFrame> frames = framesFromLog(log, robot);

  io::ViewServerOptions so;
  so.host = o.host;
  so.port = o.port;
  so.web_root = web_root->parent_path();
  so.urdf = robot.urdf_path;
  so.joint_names = names;
  setRobotGeometry(robot, so);
  so.mode = fmt::format("replay {} ({})", fs::path(o.replay).filename().string(), robot.name);
  so.solver = "from log";
  io::ViewServer server(so);
  server.setReplay(frames);  // each page plays its own copy (GET /replay), on its own timeline
  if (o.json) {  // one object at start: scripts need the address while the view runs
    io::JsonWriter j;
    j.beginObject();
    j.field("telewalk_version", runtime::telewalkVersion());
    j.field("url", fmt::format("http://{}:{}/", o.host, server.port()));
    j.field("replay", o.replay);
    j.field("frames", static_cast<long>(frames.size()));
    j.field("duration_s", frames.back().t - frames.front().t);
    j.field("robot", robot.name);
    j.field("robot_toml", robot.toml_path.string());
    j.field("robot_source", log_robot->source);
    j.endObject();
    fmt::print("{}\n", j.str());
  } else {
    fmt::print("telewalk view: http://{}:{}/ (replay of {}, {} frames, {:.2f} s; robot {} from {}, {})\n", o.host,
               server.port(), o.replay, frames.size(), frames.back().t - frames.front().t, robot.name,
               robot.toml_path.string(), log_robot->source);
  }
  std::fflush(stdout);

  std::signal(SIGINT, onViewSignal);
  std::signal(SIGTERM, onViewSignal);
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const double t0 = frames.front().t, span = std::max(frames.back().t - t0, 1e-3);
  std::size_t k = 0;
  auto wall_k0 = Clock::now();  // wall time of the current loop's first frame
  while (!g_interrupted) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
    if (o.duration > 0 && elapsed >= o.duration) break;
    const double t_play = std::chrono::duration<double>(Clock::now() - wall_k0).count() * o.speed;
    if (t_play > span) {
      if (o.once) break;
      wall_k0 = Clock::now();
      k = 0;
      continue;
    }
    while (k + 1 < frames.size() && frames[k + 1].t - t0 <= t_play) ++k;
    server.publish(frames[k]);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // 50 Hz to the browser
  }
  server.stop();
  return 0;
}

}  // namespace

void addViewCommands(CLI::App& app, int& exit_code) {
  CLI::App* view = app.add_subcommand("view", "Browser 3D view of the robot (three.js), replaying a .mat log");
  static ViewOptions o;
  view->add_option("--replay", o.replay, "The .mat log written by `telewalk walk --log`")->required();
  view->add_option("--port", o.port, "TCP port on the host (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  view->add_option("--host", o.host, "Address to listen on")->capture_default_str();
  view->add_option("--robot", o.robot,
                   "Robot TOML (URDF and joint order); default: the one the log names, checked against the log's hashes");
  view->add_option("--speed", o.speed, "Replay speed factor")->capture_default_str()->check(CLI::PositiveNumber);
  view->add_option("--duration", o.duration, "Stop after this many wall seconds (0: until Ctrl-C)")->capture_default_str();
  view->add_flag("--once", o.once, "Play the log once, then exit (default: loop)");
  view->add_flag("--json", o.json, "Print the view's address as one JSON object (at start)");
  view->callback([&exit_code] {
    try {
      exit_code = runView(o);
    } catch (const io::ConfigError& e) {
      reportError("view", e);
      exit_code = 2;
    } catch (const model::ModelError& e) {
      reportError("view", e);
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
