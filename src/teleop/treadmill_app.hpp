#pragma once
// The treadmill application (paper eq. 1): operator speed v_u and yaw theta_u, robot yaw theta_r ->
// planar goal x = v cos(theta_u - theta_r), y = v sin(theta_u - theta_r) in the robot's mid-feet frame,
// with the public implementation's refinements: dead zones on the angle error and the speed, a goal
// scale, rejection of yaw jumps, and saturation to what the robot can walk (the human walks faster).
// It runs on the robot side, where theta_r is known, from the treadmill readouts in each command.
#include <optional>

#include <Eigen/Core>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::teleop {

struct TreadmillOptions {
  double angle_deadzone_rad = 0.05;  ///< heading errors below this count as zero
  double speed_deadzone_mps = 0.05;  ///< operator speeds below this count as standing
  double goal_scale_s = 2.0;         ///< goal distance = scale * speed (reference implementation: 2.0)
  double max_robot_speed_mps = 0.2;  ///< the operator's speed is saturated to this before scaling
  double max_yaw_jump_rad = 0.15;    ///< a yaw change larger than this in one sample is rejected

  static TreadmillOptions fromConfig(const io::ConfigTable& table);
};

class TreadmillApp {
 public:
  explicit TreadmillApp(const TreadmillOptions& options) : o_(options) {}
  /// Yaw offsets: the operator's heading theta_u0 and the robot's theta_r0 that mean "aligned".
  void align(double user_yaw_rad, double robot_yaw_rad);
  /// The planar goal for this sample, or nullopt when the sample is rejected (a yaw jump).
  std::optional<Eigen::Vector2d> update(double user_speed_mps, double user_yaw_rad, double robot_yaw_rad);
  long rejectedJumps() const { return rejected_; }
  bool aligned() const { return aligned_; }

 private:
  TreadmillOptions o_;
  bool aligned_ = false;
  double user0_ = 0, robot0_ = 0, last_user_ = 0;
  long rejected_ = 0;
};

}  // namespace telewalk::teleop
