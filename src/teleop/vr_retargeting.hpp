#pragma once
// The VR application (paper eqs. 2 and 3): hand poses V_T_Hu and head orientation in the headset's
// inertial frame V -> the retargeting frame R = Rz(theta_ref) (re-centred when the user turns by more
// than a threshold) -> hand positions relative to the head, scaled by the user ratio -> robot
// head-to-hand targets H_T_Hr through the constant robot-specific transforms H_R_R and Hu_T_Hr, plus
// the head orientation for the neck. Targets are smoothed by a min-jerk filter.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::teleop {

struct VrOptions {
  double scale = 0.63;                  ///< hand position scale (reference: 0.63); see calibrate()
  double robot_arm_span_m = 0.8;        ///< for calibrate(): robot arm span
  double recentre_yaw_rad = 0.2;        ///< re-centre R when the user's yaw moved this far from it
  double smoothing_time_s = 0.1;        ///< min-jerk settling time of the hand targets
  Eigen::Vector3d left_hand_home_H{0.12, 0.21, -0.33};   ///< hand offset when the operator's hand is at rest
  Eigen::Vector3d right_hand_home_H{0.12, -0.21, -0.33};

  static VrOptions fromConfig(const io::ConfigTable& table);
};

/// Min-jerk smoothing of a 3-D point: each new target starts a quintic from the current position,
/// velocity and acceleration that reaches the target at rest after `T` seconds.
class MinJerkFilter3 {
 public:
  explicit MinJerkFilter3(double T = 0.1) : T_(T) {}
  void reset(const Eigen::Vector3d& p);
  void setTarget(const Eigen::Vector3d& target);
  /// Advances by dt and returns the smoothed position.
  const Eigen::Vector3d& step(double dt);
  const Eigen::Vector3d& position() const { return p_; }

 private:
  double T_;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero(), a_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> coeff_ = Eigen::Matrix<double, 3, 6>::Zero();
  double t_ = 0;
  bool active_ = false;
};

struct VrSample {
  Eigen::Isometry3d V_T_head = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d V_T_left = Eigen::Isometry3d::Identity(), V_T_right = Eigen::Isometry3d::Identity();
  double user_yaw_rad = 0;  ///< the operator's heading (treadmill or headset)
};

struct RobotHandTargets {
  Eigen::Isometry3d H_T_left = Eigen::Isometry3d::Identity(), H_T_right = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond neck = Eigen::Quaterniond::Identity();  ///< head rotation relative to forward
};

class VrRetargeting {
 public:
  explicit VrRetargeting(const VrOptions& options);
  /// Sets the scale from the operator's measured arm span (robot arm span / operator arm span).
  void calibrate(double operator_arm_span_m);
  /// The operator's rest pose: hand offsets relative to the head that map to the robot's home hands.
  void setRest(const VrSample& rest);
  const RobotHandTargets& update(const VrSample& s, double dt);
  double scale() const { return o_.scale; }
  double retargetingYaw() const { return theta_ref_; }

 private:
  VrOptions o_;
  double theta_ref_ = 0;
  bool initialised_ = false;
  Eigen::Vector3d rest_left_R_ = Eigen::Vector3d::Zero(), rest_right_R_ = Eigen::Vector3d::Zero();
  MinJerkFilter3 left_, right_;
  RobotHandTargets out_;
};

}  // namespace telewalk::teleop
