// telewalk model check ROBOT.toml [--json]: load a robot and print what the controller will use.
#include <fmt/format.h>

#include <numbers>

#include "apps/commands.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"

namespace telewalk::apps {

namespace {

struct FrameReport {
  std::string role, name;
  Eigen::Vector3d p;
  Eigen::Vector3d rpy;
};

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

int runModelCheck(const std::string& path, bool json) {
  using model::RobotDescription;
  const RobotDescription robot = RobotDescription::load(path);
  const model::RobotModel& m = robot.model;
  model::RobotData data(m);
  model::forwardKinematics(m, data, Eigen::Isometry3d::Identity(), robot.home_posture);
  // Report frame poses relative to the midpoint of the soles, as the robot would stand.
  const Eigen::Isometry3d X_WL = model::framePose(m, data, robot.frames.left_sole);
  const Eigen::Isometry3d X_WR = model::framePose(m, data, robot.frames.right_sole);
  Eigen::Isometry3d X_WM = X_WL;
  X_WM.translation() = 0.5 * (X_WL.translation() + X_WR.translation());
  const Eigen::Isometry3d X_MW = X_WM.inverse();
  std::vector<FrameReport> frames;
  const std::pair<const char*, int> roles[] = {
      {"left_sole", robot.frames.left_sole}, {"right_sole", robot.frames.right_sole},
      {"left_hand", robot.frames.left_hand}, {"right_hand", robot.frames.right_hand},
      {"head", robot.frames.head},           {"torso", robot.frames.torso},
      {"base", robot.frames.base}};
  for (const auto& [role, f] : roles) {
    const Eigen::Isometry3d X = X_MW * model::framePose(m, data, f);
    frames.push_back({role, m.frame(f).name, X.translation(), rollPitchYaw(X.linear())});
  }
  const Eigen::Vector3d com = X_MW * model::centerOfMass(data);
  constexpr double kRadToDeg = 180.0 / std::numbers::pi;

  if (json) {
    io::JsonWriter w;
    w.beginObject();
    w.field("name", robot.name);
    w.field("urdf", robot.urdf_path.string());
    w.field("mass_kg", m.totalMass());
    w.field("dof", m.nJoints());
    w.field("nv", m.nv());
    w.field("bodies", m.nBodies());
    w.field("frames", m.nFrames());
    w.field("urdf_links", m.nUrdfLinks());
    w.field("urdf_joints", m.nUrdfJoints());
    w.key("controlled_joints");
    w.beginArray();
    for (int j = 0; j < m.nJoints(); ++j) {
      const auto& jt = m.joint(j);
      w.beginObject();
      w.field("name", jt.name);
      w.field("lower", jt.lower);
      w.field("upper", jt.upper);
      w.field("velocity_limit", jt.velocity_limit);
      w.field("home", robot.home_posture[j]);
      w.endObject();
    }
    w.endArray();
    w.key("locked_joints");
    w.beginObject();
    for (const auto& [name, v] : m.lockedJoints()) w.field(name, v);
    w.endObject();
    w.key("home_frames");
    w.beginObject();
    for (const auto& f : frames) {
      w.key(f.role);
      w.beginObject();
      w.field("frame", f.name);
      w.field("position_m", f.p);
      w.field("rpy_rad", f.rpy);
      w.endObject();
    }
    w.endObject();
    w.field("home_com_m", com);
    w.endObject();
    fmt::print("{}\n", w.str());
    return 0;
  }
  fmt::print("robot        {}\n", robot.name);
  fmt::print("urdf         {} ({} links, {} joints)\n", robot.urdf_path.string(), m.nUrdfLinks(), m.nUrdfJoints());
  fmt::print("mass         {:.3f} kg\n", m.totalMass());
  fmt::print("dof          {} controlled joints, nv = {} (6 base + joints), {} bodies after merging, {} frames\n",
             m.nJoints(), m.nv(), m.nBodies(), m.nFrames());
  fmt::print("\n{:<20} {:>10} {:>10} {:>10} {:>12}\n", "controlled joint", "lower deg", "upper deg", "home deg",
             "vel rad/s");
  for (int j = 0; j < m.nJoints(); ++j) {
    const auto& jt = m.joint(j);
    fmt::print("{:<20} {:>10.2f} {:>10.2f} {:>10.2f} {:>12.2f}\n", jt.name, jt.lower * kRadToDeg,
               jt.upper * kRadToDeg, robot.home_posture[j] * kRadToDeg, jt.velocity_limit);
  }
  if (!m.lockedJoints().empty()) {
    fmt::print("\nlocked joints:");
    for (const auto& [name, v] : m.lockedJoints()) fmt::print(" {}={:.1f}deg", name, v * kRadToDeg);
    fmt::print("\n");
  }
  fmt::print("\nhome posture, frames relative to the midpoint of the soles (left sole axes):\n");
  fmt::print("{:<11} {:<12} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9}\n", "role", "frame", "x m", "y m", "z m",
             "roll deg", "pitch deg", "yaw deg");
  for (const auto& f : frames)
    fmt::print("{:<11} {:<12} {:>8.4f} {:>8.4f} {:>8.4f} {:>9.2f} {:>9.2f} {:>9.2f}\n", f.role, f.name, f.p.x(),
               f.p.y(), f.p.z(), f.rpy.x() * kRadToDeg, f.rpy.y() * kRadToDeg, f.rpy.z() * kRadToDeg);
  fmt::print("{:<11} {:<12} {:>8.4f} {:>8.4f} {:>8.4f}\n", "com", "", com.x(), com.y(), com.z());
  return 0;
}

}  // namespace

void addModelCommands(CLI::App& app, int& exit_code) {
  CLI::App* model = app.add_subcommand("model", "Robot model tools");
  model->require_subcommand(1);
  CLI::App* check = model->add_subcommand("check", "Load a robot TOML and its URDF and print the model");
  static std::string path;
  static bool json = false;
  check->add_option("robot_toml", path, "Robot description TOML (e.g. models/icub/robot.toml)")->required();
  check->add_flag("--json", json, "Print one JSON object");
  check->callback([&exit_code] {
    try {
      exit_code = runModelCheck(path, json);
    } catch (const io::ConfigError& e) {
      fmt::print(stderr, "telewalk model check: {}\n", e.what());
      exit_code = 2;
    } catch (const model::ModelError& e) {
      fmt::print(stderr, "telewalk model check: {}\n", e.what());
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
