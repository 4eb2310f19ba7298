#pragma once
// What a simulated robot offers beyond io::RobotInterface: integration of part of a control period
// with the references in force, and the ground truth that the runtime reports (fall state, foot slip,
// pushes, true CoM velocity, plant mass). The time-true robot (sim/cycle_timing.hpp) needs the first
// to apply each cycle's references when the controller's computation really ended, not at the period
// boundary; runtime::ControlSession needs the rest so that it runs on either engine (the Simbody plant,
// the MuJoCo robot) unchanged. An engine implements it once.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "io/robot_interface.hpp"

namespace telewalk::sim {

/// Checked at every cycle; latched once fallen.
struct FallState {
  bool fallen = false;
  double time_s = 0;
  std::string reason;
};

/// Ground-truth slip of the feet while they carry load (true normal force >= 15 % of the weight at both
/// ends of a control cycle): per foot, the horizontal path length of its sole origin [m] and its net
/// displacement in W [m], summed since reset. The leg odometry assumes a loaded foot at rest, so this
/// is the share of the estimate's drift that the kinematics cannot see.
struct FootSlip {
  double path_m[2] = {0, 0};
  Eigen::Vector2d net_W[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

/// A scheduled push of the plant setup that has started, with its start time [s] (a phase-triggered
/// push starts when its phase first comes after its `time_s`).
struct AppliedPush {
  std::string name;
  double time_s = 0;
};

class SimulatedRobot : public io::RobotInterface {
 public:
  /// Places the robot at base pose X_WB with joints s, at rest; servo references = s. The sensor
  /// pipeline restarts (latency buffer filled with the first sample, seeded noise from the start).
  virtual void reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) = 0;
  /// Integrates the dynamics up to simulated time `t_s` [s] with the references in force, without
  /// taking a sensor sample. `t_s` lies within the current period (between the last boundary and the
  /// next one); waitForNextCycle() then integrates the rest of the period and samples the sensors.
  virtual void integrateWithinPeriod(double t_s) = 0;
  /// Simulated time [s] of the last period boundary (the start of the current cycle).
  virtual double cycleStartTime() const = 0;
  virtual bool hasFallen() const = 0;

  virtual const FallState& fallState() const = 0;
  /// Simulated time [s] now.
  virtual double time() const = 0;
  /// Wall-clock seconds spent integrating so far (for the real-time factor).
  virtual double integrationWallSeconds() const = 0;
  virtual Eigen::Isometry3d trueBasePose() const = 0;
  /// Velocity [m/s] of the simulated robot's centre of mass, in W.
  virtual Eigen::Vector3d trueComVelocity() const = 0;
  /// Total mass [kg] of the simulated bodies (differs from the model's under a model mismatch).
  virtual double plantMass() const = 0;
  virtual std::vector<AppliedPush> appliedPushes() const = 0;
  virtual const FootSlip& footSlip() const = 0;
  /// External force [N] on the base's centre of mass (Simbody: its origin), in W, for the next
  /// `duration_s` (a push).
  virtual void push(const Eigen::Vector3d& force_W, double duration_s) = 0;
};

}  // namespace telewalk::sim
