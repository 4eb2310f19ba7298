// telewalk model check ROBOT.toml [--config WALK.toml] [--json]: load a robot and print what the
// controller will use: joints, frames, contact source and soles, derived CoM height and omega, joint
// groups, the tasks that are on, and warnings (with --config also the config's overrides).
#include <fmt/format.h>

#include <numbers>
#include <optional>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "runtime/walk_run.hpp"
#include "io/json_writer.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "sim/mujoco/mujoco_robot.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::apps {

namespace {

struct FrameReport {
  std::string role, name;
  Eigen::Vector3d p;
  Eigen::Vector3d rpy;
  const model::FrameOffset* offset = nullptr;  ///< set when the robot TOML declares it as an offset from a link
};

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

std::string jointList(const model::RobotDescription& robot, const model::JointGroup& g) {
  std::string s;
  for (int j : g.joints) s += fmt::format("{}{}", s.empty() ? "" : " ", robot.model.joint(j).name);
  return s;
}

// Which tasks of the whole-body QP this robot has, with the reason when one is off.
std::vector<std::pair<std::string, std::string>> taskReport(const model::RobotDescription& r) {
  using model::JointRole;
  auto state = [&](int frame, JointRole role, const char* frame_key, const char* role_name) -> std::string {
    if (frame < 0) return fmt::format("off (no [frames] {})", frame_key);
    if (!r.hasRole(role)) return fmt::format("off (no joint group with role \"{}\")", role_name);
    return "on";
  };
  return {{"hands", state(r.frames.left_hand, JointRole::Arm, "left_hand/right_hand", "arm")},
          {"neck", state(r.frames.head, JointRole::Neck, "head", "neck")},
          {"torso", state(r.frames.torso, JointRole::Torso, "torso", "torso")}};
}

// --mujoco: what MuJoCo compiled from the robot (io::ConfigError with MuJoCo's message if it cannot).
sim::MujocoModelReport mujocoReport(const model::RobotDescription& robot) {
  return sim::MujocoRobot(robot, {}, {}).report();
}

int runModelCheck(const std::string& path, const std::string& config, bool json, bool mujoco) {
  using model::RobotDescription;
  const RobotDescription robot = RobotDescription::load(path);
  std::optional<sim::MujocoModelReport> mj;
  if (mujoco) mj = mujocoReport(robot);
  std::vector<std::string> warnings = robot.warnings;
  double com_height_used = robot.derived.com_height_m;
  std::optional<trajectory::SoleBox> zmp_used;  // with --config: the ZMP boxes the controller will use
  std::optional<trajectory::UnicyclePlanner::Options> planner_used;  // with --config: the gait sizes the planner uses
  if (!config.empty()) {
    const io::ConfigFile cfg = io::ConfigFile::load(config);
    // Everything `walk` checks, with this robot: a config that `walk` would refuse is refused here too.
    runtime::validateWalkConfig(cfg.root(), "", path);
    const control::WalkingControllerOptions o = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
    for (const std::string& w : o.layers.trajectory.warnings) warnings.push_back(w);
    com_height_used = o.layers.trajectory.dcm.com_height;
    zmp_used = o.layers.trajectory.feet.zmp_box;
    planner_used = o.layers.trajectory.planner;
  }
  const auto tasks = taskReport(robot);
  const char* source = robot.contact.source == model::RobotContact::Source::Declared ? "declared" : "collision-boxes";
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
    if (f < 0) continue;
    const Eigen::Isometry3d X = X_MW * model::framePose(m, data, f);
    const model::FrameOffset* offset = nullptr;
    for (const model::FrameOffset& o : robot.options.added_frames)
      if (o.name == m.frame(f).name) offset = &o;
    frames.push_back({role, m.frame(f).name, X.translation(), rollPitchYaw(X.linear()), offset});
  }
  const Eigen::Vector3d com = X_MW * model::centerOfMass(data);
  constexpr double kRadToDeg = 180.0 / std::numbers::pi;

  if (json) {
    io::JsonWriter w;
    w.beginObject();
    w.field("telewalk_version", runtime::telewalkVersion());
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
      w.field("velocity_limit", robot.velocity_limits[j]);
      w.field("effort_limit", robot.effort_limits[j]);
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
      if (f.offset) {
        w.field("offset_from_link", f.offset->link);
        w.field("offset_xyz_m", Eigen::Vector3d(f.offset->X_link_frame.translation()));
        w.field("offset_rpy_rad", rollPitchYaw(f.offset->X_link_frame.linear()));
      }
      w.endObject();
    }
    w.endObject();
    w.field("home_com_m", com);
    const model::RobotGait& gait = robot.derived.gait;
    w.key("gait");
    w.beginObject();
    w.field("source", gait.source);
    w.field("leg_length_m", gait.leg_length_m);
    w.field("step_width_m", gait.step_width_m);
    w.field("min_step_width_m", gait.min_step_width_m);
    w.field("max_step_length_m", gait.max_step_length_m);
    w.field("max_turn_per_step_deg", gait.max_turn_per_step_deg);
    if (planner_used) {
      w.key("planner_uses");  // after the walk config's [planner] overrides
      w.beginObject();
      w.field("nominal_width", planner_used->nominal_width);
      w.field("min_width", planner_used->min_width);
      w.field("max_step_length", planner_used->max_step_length);
      w.field("max_angle_variation_deg", planner_used->max_angle_variation_deg);
      w.endObject();
    }
    w.endObject();
    w.key("contact");
    w.beginObject();
    w.field("source", source);
    w.field("detail", robot.contact.detail);
    const char* side[2] = {"left", "right"};
    for (int f = 0; f < 2; ++f) {
      const model::SoleRectangle& r = robot.contact.sole[f];
      const model::SoleRectangle& z = robot.contact.zmp_box[f];
      w.key(fmt::format("{}_sole", side[f]));
      w.beginObject();
      w.field("x", Eigen::Vector2d(r.x_min, r.x_max));
      w.field("y", Eigen::Vector2d(r.y_min, r.y_max));
      w.field("z", r.z);
      w.endObject();
      if (robot.contact.zmp_box_declared) {
        w.key(fmt::format("{}_zmp", side[f]));
        w.beginObject();
        w.field("x", Eigen::Vector2d(z.x_min, z.x_max));
        w.field("y", Eigen::Vector2d(z.y_min, z.y_max));
        w.endObject();
      }
    }
    w.field("zmp_offset", robot.contact.zmp_offset);
    w.endObject();
    w.field("com_height_m", robot.derived.com_height_m);
    w.field("omega_radps", robot.derived.omega_radps);
    w.field("com_height_used_m", com_height_used);
    w.key("joint_groups");
    w.beginArray();
    for (const auto& g : robot.groups) {
      w.beginObject();
      w.field("name", g.name);
      w.field("role", model::roleName(g.role));
      w.key("joints");
      w.beginArray();
      for (int j : g.joints) w.value(m.joint(j).name);
      w.endArray();
      if (g.servo_kp > 0) {
        w.field("servo_kp", g.servo_kp);
        w.field("servo_kd", g.servo_kd);
      }
      if (g.posture_weight > 0) w.field("posture_weight", g.posture_weight);
      if (g.posture_gain >= 0) w.field("posture_gain", g.posture_gain);
      w.endObject();
    }
    w.endArray();
    w.key("ungrouped_joints");
    w.beginArray();
    for (int j = 0; j < m.nJoints(); ++j)
      if (robot.joint_group[j] < 0) w.value(m.joint(j).name);
    w.endArray();
    w.key("tasks");
    w.beginObject();
    for (const auto& [task, st] : tasks) w.field(task, st);
    w.endObject();
    w.key("warnings");
    w.beginArray();
    for (const auto& x : warnings) w.value(x);
    w.endArray();
    if (mj) {
      w.key("mujoco");
      w.beginObject();
      w.field("bodies", mj->n_bodies);
      w.field("geoms", mj->n_geoms);
      w.field("contact_spheres", mj->n_contact_spheres);
      w.field("joints", mj->n_joints);
      w.field("nq", mj->nq);
      w.field("nv", mj->nv);
      w.field("motors", mj->n_motors);
      w.field("mass_kg", mj->mass_kg);
      w.field("urdf_mass_kg", mj->urdf_mass_kg);
      w.endObject();
    }
    w.endObject();
    fmt::print("{}\n", w.str());
    return 0;
  }
  fmt::print("robot        {}\n", robot.name);
  fmt::print("urdf         {} ({} links, {} joints)\n", robot.urdf_path.string(), m.nUrdfLinks(), m.nUrdfJoints());
  fmt::print("mass         {:.3f} kg\n", m.totalMass());
  fmt::print("dof          {} controlled joints, nv = {} (6 base + joints), {} bodies after merging, {} frames\n",
             m.nJoints(), m.nv(), m.nBodies(), m.nFrames());
  // Columns as wide as the longest name (another family's names are longer than the iCub's).
  std::size_t joint_w = std::string_view("controlled joint").size(), frame_w = std::string_view("frame").size();
  for (int j = 0; j < m.nJoints(); ++j) joint_w = std::max(joint_w, m.joint(j).name.size());
  for (const auto& f : frames) frame_w = std::max(frame_w, f.name.size());
  fmt::print("\n{:<{}} {:>10} {:>10} {:>10} {:>12} {:>11}\n", "controlled joint", joint_w, "lower deg", "upper deg",
             "home deg", "vel rad/s", "effort N m");
  for (int j = 0; j < m.nJoints(); ++j) {
    const auto& jt = m.joint(j);
    fmt::print("{:<{}} {:>10.2f} {:>10.2f} {:>10.2f} {:>12.2f} {:>11.2f}\n", jt.name, joint_w, jt.lower * kRadToDeg,
               jt.upper * kRadToDeg, robot.home_posture[j] * kRadToDeg, robot.velocity_limits[j], robot.effort_limits[j]);
  }
  if (!m.lockedJoints().empty()) {
    fmt::print("\nlocked joints:");
    for (const auto& [name, v] : m.lockedJoints()) fmt::print(" {}={:.1f}deg", name, v * kRadToDeg);
    fmt::print("\n");
  }
  fmt::print("\nhome posture, frames relative to the midpoint of the soles (left sole axes):\n");
  fmt::print("{:<11} {:<{}} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9}\n", "role", "frame", frame_w, "x m", "y m", "z m",
             "roll deg", "pitch deg", "yaw deg");
  for (const auto& f : frames)
    fmt::print("{:<11} {:<{}} {:>8.4f} {:>8.4f} {:>8.4f} {:>9.2f} {:>9.2f} {:>9.2f}\n", f.role, f.name, frame_w, f.p.x(),
               f.p.y(), f.p.z(), f.rpy.x() * kRadToDeg, f.rpy.y() * kRadToDeg, f.rpy.z() * kRadToDeg);
  fmt::print("{:<11} {:<{}} {:>8.4f} {:>8.4f} {:>8.4f}\n", "com", "", frame_w, com.x(), com.y(), com.z());
  for (const auto& f : frames) {
    if (!f.offset) continue;
    const Eigen::Vector3d t = f.offset->X_link_frame.translation(), a = rollPitchYaw(f.offset->X_link_frame.linear());
    fmt::print("{:<11} {:<{}} declared in the robot TOML: offset from link '{}' xyz [{:.4f}, {:.4f}, {:.4f}] m, rpy "
               "[{:.2f}, {:.2f}, {:.2f}] deg\n", f.role, f.name, frame_w, f.offset->link, t.x(), t.y(), t.z(),
               a.x() * kRadToDeg, a.y() * kRadToDeg, a.z() * kRadToDeg);
  }

  fmt::print("\ncontact      {} ({})\n", source, robot.contact.detail);
  const char* side[2] = {"left", "right"};
  for (int f = 0; f < 2; ++f) {
    const model::SoleRectangle& r = robot.contact.sole[f];
    fmt::print("  {:<5} sole x [{:.4f}, {:.4f}] y [{:.4f}, {:.4f}] m at z {:.4f} m in {}\n", side[f], r.x_min, r.x_max,
               r.y_min, r.y_max, r.z, m.frame(f == 0 ? robot.frames.left_sole : robot.frames.right_sole).name);
  }
  for (int f = 0; f < 2 && robot.contact.zmp_box_declared; ++f) {
    const model::SoleRectangle& z = robot.contact.zmp_box[f];
    fmt::print("  {:<5} ZMP box x [{:.4f}, {:.4f}] y [{:.4f}, {:.4f}] m\n", side[f], z.x_min, z.x_max, z.y_min, z.y_max);
  }
  if (!robot.contact.zmp_box_declared) {
    fmt::print("  ZMP boxes: the soles scaled by the walk config's [feet] zmp_box_ratio\n");
    for (int f = 0; f < 2 && zmp_used; ++f) {
      const trajectory::SoleRect& z = f == 0 ? zmp_used->left : zmp_used->right;
      fmt::print("  {:<5} ZMP box x [{:.4f}, {:.4f}] y [{:.4f}, {:.4f}] m (from --config)\n", side[f], z.x_min, z.x_max,
                 z.y_min, z.y_max);
    }
  }
  fmt::print("  nominal ZMP ({:.4f}, {:.4f}) m in the left sole frame\n", robot.contact.zmp_offset.x(),
             robot.contact.zmp_offset.y());
  fmt::print("CoM height   {:.4f} m above the soles at the home posture, omega {:.3f} 1/s{}\n",
             robot.derived.com_height_m, robot.derived.omega_radps,
             config.empty() ? "" : fmt::format(" (the config uses {:.4f} m)", com_height_used));
  const model::RobotGait& gait = robot.derived.gait;
  fmt::print("gait         step width {:.4f} m (min {:.4f}), max step length {:.4f} m (leg {:.4f} m), turn per step "
             "{:.1f} deg ({})\n", gait.step_width_m, gait.min_step_width_m, gait.max_step_length_m, gait.leg_length_m,
             gait.max_turn_per_step_deg, gait.source);
  if (planner_used)
    fmt::print("             the config's planner uses: nominal_width {:.4f}, min_width {:.4f}, max_step_length {:.4f} m, "
               "max_angle_variation_deg {:.1f}\n", planner_used->nominal_width, planner_used->min_width,
               planner_used->max_step_length, planner_used->max_angle_variation_deg);
  fmt::print("\njoint groups:\n");
  for (const auto& g : robot.groups) {
    fmt::print("  {:<10} {:<6}", g.name, model::roleName(g.role));
    if (g.servo_kp > 0) fmt::print(" servo {:g}/{:g}", g.servo_kp, g.servo_kd);
    if (g.posture_weight > 0 || g.posture_gain >= 0)
      fmt::print(" posture {}/{}", g.posture_weight > 0 ? fmt::format("{:g}", g.posture_weight) : "default",
                 g.posture_gain >= 0 ? fmt::format("{:g}", g.posture_gain) : "default");
    fmt::print(": {}\n", jointList(robot, g));
  }
  std::string ungrouped;
  for (int j = 0; j < m.nJoints(); ++j)
    if (robot.joint_group[j] < 0) ungrouped += " " + m.joint(j).name;
  if (!ungrouped.empty()) fmt::print("  in no group (default gains, role other):{}\n", ungrouped);
  fmt::print("tasks        ");
  for (std::size_t i = 0; i < tasks.size(); ++i) fmt::print("{}{} {}", i ? "; " : "", tasks[i].first, tasks[i].second);
  fmt::print("\n");
  for (const auto& x : warnings) fmt::print("warning      {}\n", x);
  if (mj) {
    fmt::print("mujoco       {} bodies (world included; fixed joints fused), {} geoms ({} sole spheres + floor), {} joints "
               "(nq {}, nv {}), {} joint motors\n",
               mj->n_bodies, mj->n_geoms, mj->n_contact_spheres, mj->n_joints, mj->nq, mj->nv, mj->n_motors);
    fmt::print("mujoco mass  {:.4f} kg (the URDF's {:.4f} kg)\n", mj->mass_kg, mj->urdf_mass_kg);
    fmt::print("mujoco body ");
    for (const std::string& b : mj->body_names) fmt::print(" {}", b);
    fmt::print("\n");
  }
  return 0;
}

}  // namespace

void addModelCommands(CLI::App& app, int& exit_code) {
  CLI::App* model = app.add_subcommand("model", "Robot model tools");
  model->require_subcommand(1);
  CLI::App* check = model->add_subcommand("check", "Load a robot TOML and its URDF and print the model");
  static std::string path, config;
  static bool json = false, mujoco = false;
  // The robot TOML positional, or --robot as `walk` and `plant` take it (one of the two).
  static std::string robot_option;
  CLI::Option* positional = check->add_option("robot_toml", path, "Robot description TOML (e.g. models/icub/robot.toml)");
  CLI::Option* named = check->add_option("--robot", robot_option, "The same as the positional robot TOML");
  positional->excludes(named);
  named->excludes(positional);
  check->add_option("--config", config, "A walk config: also report its overrides of the robot's values");
  check->add_flag("--json", json, "Print one JSON object");
  check->add_flag("--mujoco", mujoco, "Also compile the robot in MuJoCo and report what its model became");
  check->callback([&exit_code] {
    if (path.empty() && robot_option.empty()) {
      fmt::print(stderr, "telewalk model check: give the robot TOML (model check ROBOT.toml, or --robot ROBOT.toml)\n");
      exit_code = 2;
      return;
    }
    try {
      exit_code = runModelCheck(path.empty() ? robot_option : path, config, json, mujoco);
    } catch (const io::ConfigError& e) {
      reportError("model check", e);
      exit_code = 2;
    } catch (const model::ModelError& e) {
      reportError("model check", e);
      exit_code = 2;
    } catch (const std::invalid_argument& e) {
      reportError("model check", e);
      exit_code = 2;
    }
  });
}

}  // namespace telewalk::apps
