#pragma once
// A robot as the controller sees it: the URDF-built RobotModel plus the robot TOML, which owns every
// robot-specific number: which joints are controlled, the values of the locked ones, the frames the
// controller uses, the home posture, the sole rectangles ([contact]), the joint groups with their roles,
// servo gains and posture weights ([joint_groups.*]) and the caps for placeholder limits ([limits]).
// Quantities that follow from the model (CoM height and omega at the home posture) are derived here.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "model/robot_model.hpp"

namespace telewalk::model {

/// Frame indices (into RobotModel::frames()) of the frames the controller needs. The soles and the base
/// are required; a hand, head or torso frame is -1 when the robot TOML does not name it.
struct RobotFrames {
  int left_sole = -1, right_sole = -1;
  int left_hand = -1, right_hand = -1;
  int head = -1, torso = -1, base = -1;
};

/// An axis-aligned rectangle in a sole frame (x forward, y left, metres), at height z of that frame.
struct SoleRectangle {
  double x_min = 0, x_max = 0;  ///< back, front
  double y_min = 0, y_max = 0;  ///< right, left
  double z = 0;                 ///< m, height of the contact plane in the sole frame (0: the sole plane)
};

/// Where the soles touch the ground: the one definition used by the simulated contact, the support
/// polygon, the ZMP limits and the view.
struct RobotContact {
  enum class Source { Declared, CollisionBoxes };
  Source source = Source::Declared;
  std::string detail;                ///< "[contact] in robot.toml" or the links whose boxes were used
  SoleRectangle sole[2];             ///< left, right: each in its own sole frame
  SoleRectangle zmp_box[2];          ///< the ZMP constraint box of each foot (inside the sole)
  bool zmp_box_declared = false;     ///< false: derived from the sole by the walk config's ratio
  Eigen::Vector2d zmp_offset{0, 0};  ///< m, nominal ZMP in the left sole frame (y mirrored for the right)
  /// Coulomb friction coefficient between the soles and the ground that the controller may count on
  /// ([contact] friction; the torque whole-body layer's friction pyramids). The simulated ground's own
  /// friction is the engine's ([sim] / the terrain), so the controller's margin is a choice.
  double friction = 0.5;
};

/// A joint's part in the body: decides which tasks exist (no neck joints: no neck task, and so on).
enum class JointRole { Leg, Arm, Torso, Neck, Other };
const char* roleName(JointRole role);

/// [joint_groups.<name>]: joints that share a role, servo gains and posture-task weights.
struct JointGroup {
  std::string name;
  JointRole role = JointRole::Other;
  std::vector<int> joints;            ///< indices into the controlled joints
  double servo_kp = -1, servo_kd = -1;  ///< [N m/rad], [N m s/rad]; < 0: the default (scaled by mass)
  double posture_weight = -1, posture_gain = -1;  ///< < 0: the whole-body QP's defaults
  /// Joint friction of the simulated robot (a plant profile with joint_friction): Coulomb [N m] and
  /// viscous [N m s/rad]; 0 when the group sets none.
  double friction_coulomb_nm = 0, friction_viscous_nms = 0;
  /// Motor reflected inertia of the simulated robot (a plant profile with reflected_inertia) [kg m^2]:
  /// rotor inertia x gear ratio^2, added to each of the group's joints' diagonal of the mass matrix; 0 when unset.
  double reflected_inertia_kgm2 = 0;
  /// Joint torque limit of the group's joints [N m]; > 0 takes precedence over the URDF's effort limit
  /// (real URDFs often carry placeholders), -1: the URDF's (placeholders capped by [limits]).
  double effort_limit_nm = -1;
  /// Motor model under torque control: the first-order bandwidth [Hz] of the joint torque loop (the
  /// delivered torque follows the commanded one with time constant 1 / (2 pi f)); 0: ideal (instant).
  double torque_bandwidth_hz = 0;
};

/// Values derived from the model at the home posture (soles level, as the robot stands).
struct RobotDerived {
  double com_height_m = 0;       ///< CoM above the mid-soles point
  double omega_radps = 0;        ///< sqrt(g / com_height) with g = kGravity
  double mass_kg = 0;
  static constexpr double kGravity = 9.81;
};

struct RobotDescription {
  std::string name;
  std::filesystem::path toml_path, urdf_path;
  ModelOptions options;
  RobotModel model;
  RobotFrames frames;
  Eigen::VectorXd home_posture;  ///< [rad or m], size model.nJoints(), inside the joint limits
  RobotContact contact;
  std::vector<JointGroup> groups;
  std::vector<JointRole> joint_role;   ///< per controlled joint (Other when in no group)
  std::vector<int> joint_group;        ///< per controlled joint: index into groups, or -1
  Eigen::VectorXd effort_limits;       ///< per joint, placeholders (>= kPlaceholderLimit) replaced by the cap
  Eigen::VectorXd velocity_limits;     ///< per joint, likewise
  RobotDerived derived;
  std::vector<std::string> warnings;   ///< what the loader replaced or could not derive

  static constexpr double kPlaceholderLimit = 1e4;

  /// True when at least one controlled joint has `role`.
  bool hasRole(JointRole role) const;

  /// Loads robot.toml and its URDF. Every error is an io::ConfigError naming the TOML file, the line,
  /// the key and what was expected (URDF problems are reported at the key that names the URDF).
  static RobotDescription load(const std::filesystem::path& robot_toml);
};

}  // namespace telewalk::model
