#pragma once
// What the controller exchanges with a robot, simulated or real. The controller reads measurements,
// writes joint position references, and waits for the next cycle; the Simbody plant implements it by
// integrating the dynamics over one period, a real robot by its drivers and a clock. Nothing here
// depends on how the robot is implemented, so one replaces the other without touching the controller.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace telewalk::io {

/// A 6-D wrench (force; torque) exerted BY the ground ON a foot, expressed in the sole frame, torque
/// about the sole frame origin. [N; N m]
using Wrench = Eigen::Matrix<double, 6, 1>;

/// An inertial measurement unit rigidly attached to the floating base, its axes those of the base frame B.
struct Imu {
  bool valid = false;  ///< false: the robot has no IMU, or no sample yet
  double time_s = 0;   ///< when this sample was taken (an IMU slower than the loop repeats samples)
  Eigen::Quaterniond orientation_WB = Eigen::Quaterniond::Identity();  ///< R_WB as the IMU's filter gives it
  Eigen::Vector3d angular_velocity_B = Eigen::Vector3d::Zero();        ///< gyroscope [rad/s], in B
  Eigen::Vector3d specific_force_B = Eigen::Vector3d::Zero();          ///< accelerometer: a - g [m/s^2], in B
};

struct RobotMeasurement {
  double time_s = 0;                ///< robot clock
  Eigen::VectorXd joint_positions;  ///< s [rad], controller joint order
  Eigen::VectorXd joint_velocities; ///< s_dot [rad/s]
  Wrench left_foot_wrench = Wrench::Zero();
  Wrench right_foot_wrench = Wrench::Zero();
  Imu imu;
  /// Ground truth for evaluation only (a simulator has it, a real robot does not). The controller
  /// must not use it; it estimates the base from legged odometry.
  /// Both are the state when the measurement was taken (a delayed measurement has delayed truth).
  bool has_ground_truth = false;
  Eigen::Isometry3d true_X_WB = Eigen::Isometry3d::Identity();
  Eigen::VectorXd true_joint_positions;  ///< [rad], without encoder noise or quantisation (sized by the robot)
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  virtual int nJoints() const = 0;
  /// Fills `m` (preallocated by the caller to nJoints()). Returns false if no valid reading exists.
  virtual bool read(RobotMeasurement& m) = 0;
  /// Sets the joint position references [rad] the joint servos track from now on. Rejects
  /// (returns false and keeps the previous references) a vector with NaN/Inf or of the wrong size.
  virtual bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) = 0;
  /// Blocks until the next control cycle: a simulator integrates one period, a real robot sleeps.
  virtual void waitForNextCycle() = 0;
  virtual double periodSeconds() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace telewalk::io
