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
  /// Joint velocity limit of the group's joints [rad/s]; > 0 takes precedence over the URDF's, -1: the
  /// URDF's (placeholders capped by [limits]).
  double velocity_limit_radps = -1;
  /// Motor model under torque control: the first-order bandwidth [Hz] of the joint torque loop (the
  /// delivered torque follows the commanded one with time constant 1 / (2 pi f)); 0: ideal (instant).
  double torque_bandwidth_hz = 0;
};

/// The gait sizes the footstep planner uses for this robot, derived from its geometry (formulas in
/// deriveGait(), README "Gait sizes") unless the robot TOML's [gait] gives them (a given step width is
/// then the width the other derived sizes follow from); a walk config's [planner] keys override both.
struct RobotGait {
  /// m, lateral distance of the feet about the path: the sole origins' distance at the home posture.
  double step_width_m = 0;
  /// m, the narrowest step: the step width less 1 cm, never closer than the soles' inner edges plus 2 cm.
  double min_step_width_m = 0;
  /// m, stance foot to new foot: hypot(step width, 0.24 x leg length), a forward step of 0.24 leg lengths
  /// (the iCub's reference 0.20 m at 0.16 m width is 0.12 m forward on its 0.50 m leg).
  double max_step_length_m = 0;
  /// deg, yaw change per step: the largest toe-in at which the inner front corner of a foot, turned about
  /// its sole origin, stays 1 cm from the other foot's inner edge at the step width; within [5, 30] deg.
  double max_turn_per_step_deg = 0;
  double leg_length_m = 0;   ///< hip (the first leg joint from the base) to sole, straight legs
  std::string source;        ///< "derived", or which values the robot TOML's [gait] gave
};

/// Values derived from the model at the home posture (soles level, as the robot stands).
struct RobotDerived {
  double com_height_m = 0;       ///< CoM above the mid-soles point
  double omega_radps = 0;        ///< sqrt(g / com_height) with g = kGravity
  double mass_kg = 0;
  RobotGait gait;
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
  /// SHA-256 of the robot TOML's and the URDF's bytes: the identity a log records, so that a replay or
  /// a plot can tell another robot's (or an edited robot's) description from the one that ran.
  std::string toml_sha256, urdf_sha256;

  static constexpr double kPlaceholderLimit = 1e4;

  /// True when at least one controlled joint has `role`.
  bool hasRole(JointRole role) const;

  /// Loads robot.toml and its URDF. Every error is an io::ConfigError naming the TOML file, the line,
  /// the key and what was expected (URDF problems are reported at the key that names the URDF).
  static RobotDescription load(const std::filesystem::path& robot_toml);
};

}  // namespace telewalk::model
