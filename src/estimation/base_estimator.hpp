#pragma once
// The floating base's pose and velocity from the robot's sensors, not from the plan:
//  - orientation: a complementary filter, the gyroscope integrated and pulled towards the IMU's
//    orientation with gain `orientation_gain` [1/s] (without an IMU sample: the stance sole assumed at
//    the orientation it had when it became the stance foot);
//  - position: leg odometry, the anchor foot's sole held where it was when it became the anchor; the
//    anchor is the one foot on the ground, and in double support passes to the other foot once the
//    anchor carries less than `anchor_load_share` of the feet's normal force (so the foot rolling off
//    its toe with little load, where feet slip, does not carry the estimate to the end of double
//    support); the new anchor is placed where the current estimate puts it (so foot slip and roll at
//    touchdown enter the estimate only through the kinematics, never through the plan). The stance
//    foot that stance() reports (the controller's reference foot) changes only when the contact
//    detector sees exactly one foot on the ground;
//  - velocity: the stance sole at rest, with the gyroscope's angular velocity (else the kinematic one).
// source = "plan" keeps the earlier odometry for comparison: stance from the plan's contact flags and
// the stance sole pinned at its planned pose.
// update() allocates nothing: every buffer is sized at construction from the model.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "io/robot_interface.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::estimation {

/// TOML table [walking_controller.base_estimator].
struct BaseEstimatorOptions {
  enum class Source { ImuKinematics, Plan };
  Source source = Source::ImuKinematics;
  double orientation_gain = 20.0;  ///< [1/s]: the IMU orientation's pull on the integrated gyroscope
  /// In double support the anchor passes to the other foot when it carries less than this share of the
  /// feet's summed normal force (0: only when it leaves the ground).
  double anchor_load_share = 0.3;
  static BaseEstimatorOptions fromConfig(const io::ConfigTable& table);
};
const char* sourceName(BaseEstimatorOptions::Source s);

class BaseEstimator {
 public:
  /// Keeps a reference to robot (it must outlive the estimator).
  BaseEstimator(const model::RobotDescription& robot, const BaseEstimatorOptions& options);

  /// Starts with the stance sole `stance` (0 left, 1 right) at X_W_sole and joints s.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& s, int stance, const Eigen::Isometry3d& X_W_sole);

  /// One cycle of `dt_s`. `contact`: feet on the ground (the contact detector's, or the plan's for
  /// source Plan); `X_W_plan_sole`: the planned sole poses (used by source Plan only).
  /// Afterwards data() holds the kinematics at the estimate.
  void update(const io::RobotMeasurement& m, const bool contact[2], const Eigen::Isometry3d X_W_plan_sole[2],
              double dt_s);

  const Eigen::Isometry3d& basePose() const { return X_WB_; }
  /// nu = (v_B, omega_B, s_dot), mixed representation (see model/kinematics.hpp).
  const Eigen::VectorXd& velocity() const { return nu_; }
  int stance() const { return stance_; }
  /// Stance changes since reset.
  long stanceSwitches() const { return stance_switches_; }
  const model::RobotData& data() const { return data_; }
  const BaseEstimatorOptions& options() const { return options_; }

 private:
  int soleFrame(int foot) const { return foot == 0 ? robot_.frames.left_sole : robot_.frames.right_sole; }

  const model::RobotDescription& robot_;
  BaseEstimatorOptions options_;
  model::RobotData data_;
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_W_anchor_ = Eigen::Isometry3d::Identity();  // the anchor foot's sole, held
  int anchor_ = 0;  // the foot that holds the position estimate
  Eigen::VectorXd nu_;
  Eigen::MatrixXd J_;
  int stance_ = 0;
  long stance_switches_ = 0;
  bool have_orientation_ = false;
  double last_imu_time_s_ = -1;
  Eigen::Vector3d last_gyro_B_ = Eigen::Vector3d::Zero();
};

}  // namespace telewalk::estimation
