#include "apps/view_log.hpp"

#include <fmt/format.h>
#include <matio.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "model/kinematics.hpp"
#include "solvers/maros_meszaros.hpp"

namespace telewalk::apps {

namespace fs = std::filesystem;

Log readLog(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw BadLog(fmt::format("{}: no such file", path.string()));
  // matio allocates what a tag declares (fuzz_view_log: 4 GB for a header field of a 2 KB file): the
  // file's structure first, as the QP reader does, then the headers of its variables.
  constexpr std::size_t kMaxDoubles = std::size_t{1} << 26;  // 512 MiB of doubles: a 5-minute walk at 1 kHz, 200 signals
  try {
    qp::checkMatStructure(path.string(), 8 * kMaxDoubles + (std::size_t{16} << 20), kMaxDoubles);
  } catch (const std::runtime_error& e) {
    throw BadLog(e.what());
  }
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) throw BadLog(fmt::format("{}: not a MATLAB .mat file", path.string()));
  Log log;
  log.samples = -1;
  // The real 2-D double variables with a name, within a total the view can hold.
  std::vector<std::string> names;
  std::size_t total = 0;
  for (matvar_t* v = nullptr; (v = Mat_VarReadNextInfo(mat)) != nullptr; Mat_VarFree(v)) {
    if (v->rank != 2 || v->class_type != MAT_C_DOUBLE || v->isComplex || !v->name || !v->dims) continue;
    const std::size_t rows = v->dims[0], cols = v->dims[1];
    if (rows > kMaxDoubles || cols > kMaxDoubles || rows * cols > kMaxDoubles - total) {
      Mat_Close(mat);
      throw BadLog(fmt::format("{}: variable '{}' of {} x {}: larger than the {} values a log may hold", path.string(),
                               v->name, rows, cols, kMaxDoubles));
    }
    total += rows * cols;
    if (std::find(names.begin(), names.end(), v->name) == names.end()) names.emplace_back(v->name);
  }
  for (const std::string& name : names) {
    matvar_t* v = Mat_VarRead(mat, name.c_str());
    if (!v) continue;
    // The variable read is the one whose header was checked (same name: the first of that name).
    if (v->rank == 2 && v->class_type == MAT_C_DOUBLE && !v->isComplex && v->data && v->dims &&
        v->dims[0] * v->dims[1] <= kMaxDoubles) {
      const std::size_t rows = v->dims[0], cols = v->dims[1];
      const auto* d = static_cast<const double*>(v->data);
      std::vector<double> data(rows * cols);
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c) data[r * cols + c] = d[c * rows + r];
      if (name == "t") log.samples = static_cast<int>(std::min<std::size_t>(rows, kMaxDoubles));
      log.signals[name] = {static_cast<int>(cols), std::move(data)};
    }
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  if (log.samples <= 0) throw BadLog(fmt::format("{}: no variable 't' (not a `telewalk walk --log` file?)", path.string()));
  // The frames read a base pose (x y z roll pitch yaw) and the joints of every sample.
  for (const auto& [name, width] : {std::pair<const char*, int>{"true_base", 6}, {"joints_measured", 1}}) {
    const auto it = log.signals.find(name);
    if (it == log.signals.end()) throw BadLog(fmt::format("{}: missing variable '{}'", path.string(), name));
    if (it->second.first < width)
      throw BadLog(fmt::format("{}: variable '{}' has {} columns, expected at least {}", path.string(), name,
                               it->second.first, width));
  }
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

std::map<std::string, std::string> readLogMetadata(const fs::path& path) {
  constexpr std::size_t kMaxTextBytes = std::size_t{1} << 20;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw BadLog(fmt::format("{}: no such file", path.string()));
  try {
    qp::checkMatStructure(path.string(), std::size_t{1} << 32, std::size_t{1} << 26);
  } catch (const std::runtime_error& e) {
    throw BadLog(e.what());
  }
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) throw BadLog(fmt::format("{}: not a MATLAB .mat file", path.string()));
  std::vector<std::string> names;
  for (matvar_t* v = nullptr; (v = Mat_VarReadNextInfo(mat)) != nullptr; Mat_VarFree(v))
    if (v->rank == 2 && v->class_type == MAT_C_CHAR && v->name && v->dims && v->dims[0] == 1 &&
        v->dims[1] <= kMaxTextBytes && std::string_view(v->name).rfind("meta_", 0) == 0)
      names.emplace_back(v->name);
  std::map<std::string, std::string> meta;
  for (const std::string& name : names) {
    matvar_t* v = Mat_VarRead(mat, name.c_str());
    if (!v) continue;
    if (v->class_type == MAT_C_CHAR && v->data && v->dims && v->dims[0] == 1 && v->dims[1] <= kMaxTextBytes &&
        (v->data_type == MAT_T_UINT8 || v->data_type == MAT_T_UTF8 || v->data_type == MAT_T_INT8) &&
        v->nbytes >= v->dims[1])
      meta[name] = std::string(static_cast<const char*>(v->data), v->dims[1]);
    else if (v->class_type == MAT_C_CHAR && v->data && v->dims && v->dims[0] == 1 && v->dims[1] <= kMaxTextBytes &&
             v->data_type == MAT_T_UINT16 && v->nbytes >= 2 * v->dims[1]) {  // scipy's savemat writes UTF-16 units
      std::string text(v->dims[1], '?');
      const auto* units = static_cast<const std::uint16_t*>(v->data);
      for (std::size_t i = 0; i < v->dims[1]; ++i)
        if (units[i] < 128) text[i] = static_cast<char>(units[i]);
      meta[name] = std::move(text);
    }
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  return meta;
}

LogRobot loadLogRobot(const fs::path& log_path, const std::map<std::string, std::string>& metadata,
                      const std::string& robot_option) {
  auto meta = [&](const char* key) -> std::string {
    const auto it = metadata.find(key);
    return it == metadata.end() ? std::string() : it->second;
  };
  const std::string logged_name = meta("meta_robot"), logged_toml = meta("meta_robot_toml");
  fs::path toml;
  std::string source;
  if (!robot_option.empty()) {
    toml = robot_option;
    source = "--robot";
  } else if (!logged_toml.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(logged_toml, ec))
      throw BadLog(fmt::format("{}: the robot TOML the log was written with, {}, is not there any more: give --robot",
                               log_path.string(), logged_toml));
    toml = logged_toml;
    source = "from the log";
  } else {
    throw BadLog(fmt::format("{}: the log does not name its robot TOML (written before meta_robot_toml was recorded; its "
                             "robot is '{}'): give --robot",
                             log_path.string(), logged_name.empty() ? "not recorded" : logged_name));
  }
  LogRobot r{model::RobotDescription::load(toml), source, {}};
  const model::RobotDescription& d = r.description;
  if (!logged_name.empty() && logged_name != d.name)
    throw BadLog(fmt::format("{}: the log was written by robot '{}', {} is robot '{}': give the robot TOML of '{}' "
                             "with --robot", log_path.string(), logged_name, toml.string(), d.name, logged_name));
  std::string names;
  for (int j = 0; j < d.model.nJoints(); ++j) names += (j ? "," : "") + d.model.joint(j).name;
  if (const std::string logged = meta("meta_joint_names"); !logged.empty() && logged != names)
    throw BadLog(fmt::format("{}: the log's joints ({}) are not the controlled joints of {} ({}): another robot or "
                             "another joint order", log_path.string(), logged, toml.string(), names));
  const std::string toml_hash = meta("meta_robot_toml_sha256"), urdf_hash = meta("meta_robot_urdf_sha256");
  if (toml_hash.empty() || urdf_hash.empty()) {
    r.warnings.push_back(fmt::format("the log records no SHA-256 of its robot description: {} is robot '{}' with "
                                     "the log's joints, but cannot be checked to be the description that ran",
                                     toml.string(), d.name));
  } else {
    if (toml_hash != d.toml_sha256)
      r.warnings.push_back(fmt::format("{} changed since the run (SHA-256 {} at the run, {} now)", toml.string(),
                                       toml_hash, d.toml_sha256));
    if (urdf_hash != d.urdf_sha256)
      r.warnings.push_back(fmt::format("{} changed since the run (SHA-256 {} at the run, {} now)", d.urdf_path.string(),
                                       urdf_hash, d.urdf_sha256));
  }
  return r;
}

namespace {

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

}  // namespace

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

}  // namespace telewalk::apps
