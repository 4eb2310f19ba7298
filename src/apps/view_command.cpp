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
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.hpp"
#include "runtime/assets.hpp"
#include "runtime/live_view.hpp"  // compiled here too, so that the live hook always builds
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "io/view_server.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};
extern "C" void onViewSignal(int) { g_interrupted = true; }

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

Log readLog(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw BadLog(fmt::format("{}: no such file", path.string()));
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) throw BadLog(fmt::format("{}: not a MATLAB .mat file", path.string()));
  Log log;
  log.samples = -1;
  matvar_t* v = nullptr;
  while ((v = Mat_VarReadNext(mat)) != nullptr) {
    if (v->rank == 2 && v->class_type == MAT_C_DOUBLE && !v->isComplex && v->data) {
      const int rows = static_cast<int>(v->dims[0]), cols = static_cast<int>(v->dims[1]);
      const auto* d = static_cast<const double*>(v->data);
      std::vector<double> data(static_cast<std::size_t>(rows) * cols);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) data[static_cast<std::size_t>(r) * cols + c] = d[static_cast<std::size_t>(c) * rows + r];
      if (std::string(v->name) == "t") log.samples = rows;
      log.signals[v->name] = {cols, std::move(data)};
    }
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  if (log.samples <= 0) throw BadLog(fmt::format("{}: no variable 't' (not a `telewalk walk --log` file?)", path.string()));
  for (const char* name : {"true_base", "joints_measured"})
    if (log.signals.find(name) == log.signals.end())
      throw BadLog(fmt::format("{}: missing variable '{}'", path.string(), name));
  // Every signal has one row per sample of 't' (the frames index them by row), and time is finite and
  // never decreasing (the replay's clock walks it: NaN or a step back stalled or scrambled the playback;
  // a repeated time is a real log: with sensor latency the first cycles read the same sample).
  for (const auto& [name, signal] : log.signals)
    if (signal.second.size() != static_cast<std::size_t>(log.samples) * static_cast<std::size_t>(signal.first))
      throw BadLog(fmt::format("{}: variable '{}' has {} rows, 't' has {}", path.string(), name,
                               signal.first > 0 ? signal.second.size() / static_cast<std::size_t>(signal.first) : 0,
                               log.samples));
  if (log.signals.at("t").first != 1)
    throw BadLog(fmt::format("{}: variable 't' has {} columns, expected 1", path.string(), log.signals.at("t").first));
  const std::vector<double>& t = log.signals.at("t").second;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]))
      throw BadLog(fmt::format("{}: t[{}] = {}: expected finite times", path.string(), k + 1, t[k]));
    if (k > 0 && t[k] < t[k - 1])
      throw BadLog(fmt::format("{}: t[{}] = {} after t[{}] = {}: expected times that never decrease", path.string(), k + 1, t[k],
                               k, t[k - 1]));
  }
  return log;
}

template <std::size_t N>
void copyRow(const Log& log, const std::string& name, int k, std::array<double, N>& out) {
  const double* r = log.row(name, k, static_cast<int>(N));
  for (std::size_t i = 0; i < N; ++i) out[i] = r ? r[i] : std::nan("");
}

/// The pose of an Euler row (x y z roll pitch yaw, R = Rz Ry Rx) of the log.
Eigen::Isometry3d poseOf(const double* r) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << r[0], r[1], r[2];
  X.linear() = (Eigen::AngleAxisd(r[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

std::vector<io::ViewFrame> framesFromLog(const Log& log, const model::RobotDescription& robot) {
  const int n_joints = robot.model.nJoints();
  // Planned footsteps: the desired sole pose in the middle of each planned contact interval (older logs
  // without desired feet: the measured ones). Executed: where each sole really was when the foot
  // sensors saw it land (true base + measured joints through the kinematics).
  std::vector<io::ViewFrame::Footstep> steps, executed;
  const bool has_contact = log.row("feet_contact", 0, 2) != nullptr;
  for (int side = 0; side < 2 && has_contact; ++side) {
    const std::string foot = side == 0 ? "left_foot_" : "right_foot_";
    const bool desired = log.row(foot + "desired", 0, 3) != nullptr;
    const std::string pos = foot + (desired ? "desired" : "measured"), rpy = foot + (desired ? "rpy_desired" : "rpy_measured");
    int start = -1;
    for (int k = 0; k <= log.samples; ++k) {
      const bool c = k < log.samples && log.row("feet_contact", k, 2)[side] > 0.5;
      if (c && start < 0) start = k;
      if (!c && start >= 0) {
        const int mid = (start + k - 1) / 2;
        const double* p = log.row(pos, mid, 3);
        const double* o = log.row(rpy, mid, 3);
        const double* b = log.row("true_base", mid, 6);
        if (p) steps.push_back({p[0], p[1], o ? o[2] : b[5], side});
        start = -1;
      }
    }
  }
  std::sort(steps.begin(), steps.end(), [](const auto& a, const auto& b) { return a.x + 1e-3 * a.y < b.x + 1e-3 * b.y; });
  if (steps.size() > static_cast<std::size_t>(io::ViewFrame::kMaxFootsteps)) steps.resize(io::ViewFrame::kMaxFootsteps);
  const char* sensed = log.row("feet_contact_sensed", 0, 2) ? "feet_contact_sensed" : "feet_contact";
  if (has_contact && log.signals.at("joints_measured").first == n_joints) {
    model::RobotData data(robot.model);
    bool was[2] = {false, false};
    for (int k = 0; k < log.samples; ++k) {
      const double* c = log.row(sensed, k, 2);
      for (int side = 0; side < 2; ++side) {
        const bool now = c[side] > 0.5;
        if (now && !was[side]) {
          const Eigen::Map<const Eigen::VectorXd> q(log.row("joints_measured", k, n_joints), n_joints);
          model::forwardKinematics(robot.model, data, poseOf(log.row("true_base", k, 6)), q);
          const Eigen::Isometry3d X = model::framePose(robot.model, data, side == 0 ? robot.frames.left_sole : robot.frames.right_sole);
          executed.push_back({X.translation().x(), X.translation().y(), std::atan2(X.linear()(1, 0), X.linear()(0, 0)), side});
        }
        was[side] = now;
      }
    }
  }
  if (executed.size() > static_cast<std::size_t>(io::ViewFrame::kMaxFootsteps))  // the last ones, as live
    executed.erase(executed.begin(), executed.end() - io::ViewFrame::kMaxFootsteps);

  std::vector<io::ViewFrame> frames(static_cast<std::size_t>(log.samples));
  for (int k = 0; k < log.samples; ++k) {
    io::ViewFrame& f = frames[static_cast<std::size_t>(k)];
    f.t = log.row("t", k, 1)[0];
    copyRow(log, "true_base", k, f.base);
    const double* q = log.row("joints_measured", k, 1);
    f.n_joints = std::min({n_joints, log.signals.at("joints_measured").first, io::ViewFrame::kMaxJoints});
    for (int j = 0; j < f.n_joints; ++j) f.joints[j] = q[j];
    copyRow(log, "com_measured", k, f.com_measured);
    copyRow(log, "com_desired", k, f.com_desired);
    copyRow(log, "dcm_measured", k, f.dcm_measured);
    copyRow(log, "dcm_desired", k, f.dcm_desired);
    copyRow(log, "zmp_measured", k, f.zmp_measured);
    copyRow(log, "zmp_desired", k, f.zmp_desired);
    copyRow(log, "left_foot_measured", k, f.left_foot);
    copyRow(log, "right_foot_measured", k, f.right_foot);
    // Foot yaw from the logged foot orientation (older logs have none: the base yaw stands in).
    const double* lo = log.row("left_foot_rpy_measured", k, 3);
    const double* ro = log.row("right_foot_rpy_measured", k, 3);
    f.feet_yaw = {lo ? lo[2] : f.base[5], ro ? ro[2] : f.base[5]};
    if (const double* c = log.row("feet_contact", k, 2)) f.contact = {c[0] > 0.5, c[1] > 0.5};
    copyRow(log, "left_hand_measured", k, f.left_hand);
    copyRow(log, "right_hand_measured", k, f.right_hand);
    copyRow(log, "left_hand_desired", k, f.left_hand_target);
    copyRow(log, "right_hand_desired", k, f.right_hand_target);
    f.n_footsteps = static_cast<int>(steps.size());
    std::copy(steps.begin(), steps.end(), f.footsteps.begin());
    f.n_executed = static_cast<int>(executed.size());
    std::copy(executed.begin(), executed.end(), f.executed.begin());
    // The operator's treadmill command (speed [m/s], heading [rad]) when the log has one.
    const double* cmd = log.row("operator_command", k, 2);
    f.command = {cmd ? cmd[0] : std::nan(""), cmd ? cmd[1] : std::nan(""), std::nan("")};
    if (const double* s = log.row("qp_solve_time_s", k, 1)) f.qp_solve_time_s = s[0];
    if (const double* s = log.row("qp_status", k, 1)) f.qp_status = static_cast<int>(s[0]);
  }
  return frames;
}

struct ViewOptions {
  std::string replay, robot = "models/icub/robot.toml", host = "127.0.0.1";
  int port = 8080;
  double speed = 1.0, duration = 0.0;
  bool once = false;
  bool json = false;
};

int runView(const ViewOptions& o) {
  if (!std::isfinite(o.duration) || o.duration < 0) {  // -1 used to serve forever
    fmt::print(stderr, "telewalk view: --duration {}: expected a finite number of seconds >= 0 (0: until Ctrl-C)\n",
               o.duration);
    return 2;
  }
  const auto web_root = findSourceTreeFile("src/apps/view/index.html");
  if (!web_root) {
    fmt::print(stderr, "telewalk view: cannot find src/apps/view/index.html next to the executable or in the source tree\n");
    return 1;
  }
  const model::RobotDescription robot = model::RobotDescription::load(resolveInputPath(o.robot));
  std::vector<std::string> names;
  for (int j = 0; j < robot.model.nJoints(); ++j) names.push_back(robot.model.joint(j).name);
  Log log;
  try {
    log = readLog(o.replay);
  } catch (const BadLog& e) {
    fmt::print(stderr, "telewalk view: {}\n", e.what());
    return 2;
  }
  const std::vector<io::ViewFrame> frames = framesFromLog(log, robot);

  io::ViewServerOptions so;
  so.host = o.host;
  so.port = o.port;
  so.web_root = web_root->parent_path();
  so.urdf = robot.urdf_path;
  so.joint_names = names;
  setSoles(robot, so);
  so.mode = "replay " + fs::path(o.replay).filename().string();
  so.solver = "from log";
  io::ViewServer server(so);
  server.setReplay(frames);  // each page plays its own copy (GET /replay), on its own timeline
  if (o.json) {  // one object at start: scripts need the address while the view runs
    io::JsonWriter j;
    j.beginObject();
    j.field("url", fmt::format("http://{}:{}/", o.host, server.port()));
    j.field("replay", o.replay);
    j.field("frames", static_cast<long>(frames.size()));
    j.field("duration_s", frames.back().t - frames.front().t);
    j.endObject();
    fmt::print("{}\n", j.str());
  } else {
    fmt::print("telewalk view: http://{}:{}/ (replay of {}, {} frames, {:.2f} s)\n", o.host, server.port(), o.replay,
               frames.size(), frames.back().t - frames.front().t);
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
  view->add_option("--port", o.port, "TCP port on the host (0: any free port, printed)")->capture_default_str();
  view->add_option("--host", o.host, "Address to listen on")->capture_default_str();
  view->add_option("--robot", o.robot, "Robot TOML (URDF and joint order)")->capture_default_str();
  view->add_option("--speed", o.speed, "Replay speed factor")->capture_default_str()->check(CLI::PositiveNumber);
  view->add_option("--duration", o.duration, "Stop after this many wall seconds (0: until Ctrl-C)")->capture_default_str();
  view->add_flag("--once", o.once, "Play the log once, then exit (default: loop)");
  view->add_flag("--json", o.json, "Print the view's address as one JSON object (at start)");
  view->callback([&exit_code] {
    try {
      exit_code = runView(o);
    } catch (const io::ConfigError& e) {
      fmt::print(stderr, "telewalk view: {}\n", e.what());
      exit_code = 2;
    } catch (const model::ModelError& e) {
      fmt::print(stderr, "telewalk view: {}\n", e.what());
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
