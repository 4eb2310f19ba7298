#pragma once
// The simulated robot: a Simbody multibody system built from its own copy of the URDF-built RobotModel
// (inertial parameters perturbed by the plant profile's seeded model mismatch, so the controller's model
// is not the plant's), with joint position servos (PD, gains from the robot TOML's joint groups,
// torque-limited by the URDF efforts with placeholders capped, optional per-group joint friction),
// compliant point contact between the corners of the robot description's sole rectangles and the
// terrain (flat z = 0 in W by default; slope, step, soft ground), scheduled pushes, and sensors like a
// real robot's (quantised noisy encoders, biased noisy F/T sensors at the soles, a base IMU at its own
// rate, a latency of whole control cycles). It implements io::RobotInterface, so the controller cannot
// tell it from hardware. Simbody stays behind a pimpl.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>

#include "io/robot_interface.hpp"
#include "sim/simulated_robot.hpp"
#include "model/robot_description.hpp"
#include "sim/plant_profile.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::sim {

/// TOML table [sim]. Defaults hold the iCub on its feet at 100 Hz control with a real-time factor
/// well below 1 on one core (see README).
struct SimbodyPlantOptions {
  double period_s = 0.01;                 ///< controller period; the plant integrates this long per cycle
  /// "semi-explicit-euler2" (second order, error estimate), "runge-kutta-merson" (fourth order), or
  /// "semi-explicit-euler" (first order, one force evaluation per step, fixed step only).
  std::string integrator = "semi-explicit-euler2";
  double accuracy = 1e-3;                 ///< integrator relative accuracy (error-controlled steps)
  double max_step_s = 2e-3;               ///< largest integrator step (error-controlled steps)
  /// > 0: every step this long, without error control (period_s must be a whole multiple of it);
  /// 0: steps chosen by the integrator's error control from accuracy and max_step_s.
  double fixed_step_s = 0;
  double gravity_mps2 = 9.81;
  double contact_stiffness_npm = 1.5e5;   ///< per contact point [N/m]
  double contact_damping_nspm = 1.5e3;    ///< per contact point [N s/m]
  double friction_coefficient = 1.0;
  double friction_transition_mps = 0.05;  ///< regularised Coulomb friction: full friction above this slip
                                          ///< (the main cost driver: 0.01 doubles the integration time)
  /// "regularised": Coulomb friction as a steep viscous law below friction_transition_mps (a loaded foot
  /// creeps under any tangential load); "bristle": an elastic bristle per contact point (a state) that
  /// sticks below mu fn and slips at it, friction_transition_mps then unused.
  std::string friction_model = "regularised";
  double friction_stiffness_npm = 1.5e5;  ///< bristle stiffness per contact point [N/m]
  double friction_damping_nspm = 1.5e3;   ///< bristle damping per contact point [N s/m]
  /// Servo gains of a joint whose robot-TOML group sets none, scaled by the robot:
  /// kp = servo_default_stiffness * m g h_com [N m/rad] (m: mass, h_com: CoM height at home),
  /// kd = servo_default_damping_s * kp.
  double servo_default_stiffness = 2.0;
  double servo_default_damping_s = 0.01;
  /// The integrator lands on every report time (period boundaries, a time-true cycle's reference
  /// arrival) instead of stepping past it and interpolating the state there: references written then act
  /// from that very instant. Off in ideal timing (bit-for-bit the runs of before); the time-true robot
  /// turns it on (runtime::ControlSession), since there the instant is what is simulated.
  bool exact_reference_times = false;
  double fall_height_ratio = 0.7;         ///< fallen if the base drops below this share of its start height
  double body_ground_clearance_m = 0.03;  ///< fallen if a non-foot body origin/CoM gets this close to the ground

  /// Reads and validates [sim]; unknown keys and out-of-range values are ConfigErrors.
  static SimbodyPlantOptions fromConfig(const io::ConfigTable& table);
};

class SimbodyPlant final : public SimulatedRobot {
 public:
  /// The feet touch the ground at the corners of robot.contact's sole rectangles. Keeps a reference
  /// to robot.model (it must outlive the plant).
  /// `setup`: profile, terrain and pushes (default: the ideal plant on flat rigid ground).
  SimbodyPlant(const model::RobotDescription& robot, const SimbodyPlantOptions& options,
               const PlantSetup& setup = {});
  ~SimbodyPlant() override;

  void reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) override;

  int nJoints() const override;
  bool read(io::RobotMeasurement& m) override;
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) override;
  /// Joint torque control: see io::JointTorqueCommand; the motor model (torque limit, the group's
  /// torque bandwidth, friction, reflected inertia) as the plant profile says.
  bool supportsTorqueCommands() const override { return true; }
  bool writeTorqueCommand(const io::JointTorqueCommand& command) override;
  void waitForNextCycle() override;
  double periodSeconds() const override;
  std::string describe() const override;
  void integrateWithinPeriod(double t_s) override;
  double cycleStartTime() const override;
  bool hasFallen() const override;

  /// External force [N] on the base origin, expressed in W, for the next `duration_s` (a push).
  void push(const Eigen::Vector3d& force_W, double duration_s) override;

  // The ground truth's types are the engines' common ones (sim/simulated_robot.hpp).
  using AppliedPush = sim::AppliedPush;
  using FallState = sim::FallState;
  using FootSlip = sim::FootSlip;
  std::vector<AppliedPush> appliedPushes() const override;
  const FallState& fallState() const override;
  double time() const override;
  /// Integrator steps attempted and taken since reset (attempted - taken: rejected by error control).
  long integratorStepsAttempted() const;
  long integratorStepsTaken() const;
  const FootSlip& footSlip() const override;
  /// Force and acceleration evaluations (system realizations) since reset: the cost driver.
  long integratorRealizations() const;
  /// Reflected inertia [kg m^2] added per joint (0: none; the profile's reflected_inertia off).
  const Eigen::VectorXd& reflectedInertia() const;
  /// Accelerations [rad/s^2] of the joints at the current state (forward dynamics, all forces).
  Eigen::VectorXd trueJointAccelerations() const;
  double integrationWallSeconds() const override;
  Eigen::Isometry3d trueBasePose() const override;
  Eigen::Vector3d trueComVelocity() const override;
  double plantMass() const override;
  /// Ground height [m] under (x, y) in W.
  double groundHeight(double x, double y) const;
  const PlantSetup& setup() const;
  int nContactPoints() const;
  /// Servo gains per joint, as used.
  const Eigen::VectorXd& servoKp() const;
  const Eigen::VectorXd& servoKd() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace telewalk::sim
