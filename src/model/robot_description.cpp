#include "model/robot_description.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "io/config.hpp"

namespace telewalk::model {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

int requireFrame(const io::ConfigTable& t, const RobotModel& model, std::string_view key) {
  const std::string name = t.getString(key);
  const int f = model.findFrame(name);
  if (f < 0) t.fail(key, fmt::format("the URDF has no link (frame) named '{}'", name));
  return f;
}

}  // namespace

RobotDescription RobotDescription::load(const std::filesystem::path& robot_toml) {
  const io::ConfigFile file = io::ConfigFile::load(robot_toml);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys({"robot", "joints", "frames", "home_posture_deg"});

  const io::ConfigTable robot = root.table("robot");
  robot.rejectUnknownKeys({"name", "urdf"});
  const std::string name = robot.getString("name");
  const std::filesystem::path urdf = robot.getPath("urdf");

  const io::ConfigTable joints = root.table("joints");
  joints.rejectUnknownKeys({"controlled", "locked_deg"});
  ModelOptions options;
  options.controlled_joints = joints.getStringArray("controlled");
  if (options.controlled_joints.empty()) joints.fail("controlled", "expected at least one controlled joint");
  if (auto locked = joints.optionalTable("locked_deg")) {
    for (const std::string& key : locked->keys())
      options.locked_joint_positions[key] = locked->getDouble(key, io::Range::between(-360, 360)) * kDegToRad;
  }

  // URDF problems are reported at the key that caused them.
  auto buildModel = [&]() -> RobotModel {
    if (!std::filesystem::exists(urdf)) robot.fail("urdf", fmt::format("file '{}' does not exist", urdf.string()));
    try {
      return RobotModel::fromUrdfFile(urdf, options);
    } catch (const ModelError& e) {
      const std::string what = e.what();
      if (what.find("controlled joint") != std::string::npos) joints.fail("controlled", what);
      if (what.find("locked joint") != std::string::npos) joints.fail("locked_deg", what);
      robot.fail("urdf", what);
    }
  };
  RobotModel model = buildModel();

  const io::ConfigTable frames_t = root.table("frames");
  frames_t.rejectUnknownKeys({"left_sole", "right_sole", "left_hand", "right_hand", "head", "torso", "base"});
  RobotFrames frames;
  frames.left_sole = requireFrame(frames_t, model, "left_sole");
  frames.right_sole = requireFrame(frames_t, model, "right_sole");
  frames.left_hand = requireFrame(frames_t, model, "left_hand");
  frames.right_hand = requireFrame(frames_t, model, "right_hand");
  frames.head = requireFrame(frames_t, model, "head");
  frames.torso = requireFrame(frames_t, model, "torso");
  frames.base = requireFrame(frames_t, model, "base");

  const io::ConfigTable home = root.table("home_posture_deg");
  Eigen::VectorXd home_posture(model.nJoints());
  for (const std::string& key : home.keys())
    if (model.findJoint(key) < 0) home.fail(key, "not a controlled joint");
  for (int j = 0; j < model.nJoints(); ++j) {
    const Joint& joint = model.joint(j);
    const double scale = joint.type == JointType::Revolute ? kDegToRad : 1.0;
    const double lo = joint.lower / scale, hi = joint.upper / scale;
    if (!home.has(joint.name)) home.fail(joint.name, "missing: every controlled joint needs a home position");
    home_posture[j] = home.getDouble(joint.name, io::Range::between(lo, hi)) * scale;
  }
  return RobotDescription{name, robot_toml, urdf, std::move(options), std::move(model), frames, home_posture};
}

}  // namespace telewalk::model
