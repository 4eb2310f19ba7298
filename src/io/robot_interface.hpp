#pragma once
// What the controller exchanges with a robot, simulated or real. The controller reads measurements,
// writes joint position references (or, on a robot with joint torque control, a torque command), and
// waits for the next cycle; the Simbody plant implements it by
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

/// A joint-level torque command, as the joint torque controllers of iCub-class robots take it. The robot
/// evaluates, at its own (servo) rate and per joint j,
///   tau_j = feedforward_torque_j + stiffness_j (position_j - s_j) + damping_j (velocity_j - s_dot_j)
/// and its motors deliver tau_j within their torque limit and bandwidth. Stiffness and damping 0 give
/// pure torque control; the whole-body torque layer sends its torques with small gains around the
/// integrated accelerations, so that a held command (a late or lost cycle) stays safe.
struct JointTorqueCommand {
  Eigen::VectorXd feedforward_torque;  ///< tau_ff [N m or N], controller joint order, size n
  Eigen::VectorXd position;            ///< s_ref [rad or m]
  Eigen::VectorXd velocity;            ///< s_dot_ref [rad/s or m/s]
  Eigen::VectorXd stiffness;           ///< >= 0 [N m/rad]
  Eigen::VectorXd damping;             ///< >= 0 [N m s/rad]

  void resize(int n) {
    feedforward_torque.setZero(n);
    position.setZero(n);
    velocity.setZero(n);
    stiffness.setZero(n);
    damping.setZero(n);
  }
  /// Every vector has size n, every entry is finite, the gains are non-negative.
  bool isValid(int n) const {
    const auto sized = [n](const Eigen::VectorXd& v) { return v.size() == n && v.allFinite(); };
    return sized(feedforward_torque) && sized(position) && sized(velocity) && sized(stiffness) &&
           sized(damping) && (stiffness.array() >= 0).all() && (damping.array() >= 0).all();
  }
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
  /// Whether the robot's joints take torque commands. A controller that needs them checks this at start
  /// and refuses to run, naming describe(), on a robot that says no.
  virtual bool supportsTorqueCommands() const { return false; }
  /// Sets the torque command the joints apply from now on (until the next command of either kind: a
  /// position reference switches the joints back to their position servos). Rejects (returns false and
  /// keeps what is in force) a command that is not isValid(nJoints()), or any command on a robot
  /// without torque control.
  virtual bool writeTorqueCommand(const JointTorqueCommand& command) {
    (void)command;
    return false;
  }
  /// Blocks until the next control cycle: a simulator integrates one period, a real robot sleeps.
  virtual void waitForNextCycle() = 0;
  virtual double periodSeconds() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace telewalk::io
