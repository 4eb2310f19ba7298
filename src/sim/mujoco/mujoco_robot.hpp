#pragma once
// The simulated robot on a second engine: MuJoCo 2.2.2 (Debian's libmujoco-dev), built from the same
// robot description as the Simbody plant, with no hand-written MJCF. The robot's URDF is fed to MuJoCo's
// URDF reader after a few edits of its text (MujocoRobot::modelText): a <mujoco><compiler/> element,
// a `world` link with a floating joint to the root link, the locked joints turned fixed at their locked
// values (MuJoCo then fuses them like the project's model does), the URDF's own collision shapes
// removed and, instead, small spheres at the corners of the robot TOML's sole rectangles on the feet
// and the ground as boxes on the world link (flat, or the plant profile's slope or step). After
// compilation, the engine parameters ([sim.mujoco]: step, friction cone, soft contact), the friction,
// the terrain's soft ground (Simbody's spring per contact point mapped onto MuJoCo's soft constraint),
// the plant profile's model mismatch and reflected inertia are written into the mjModel.
//
// Actuation is computed here at every physics step, as the Simbody plant does: position mode is the
// same PD servo law with the same gains and effort limits (tau = clamp(kp (q_ref - q) - kd q_dot,
// +-effort) - friction); torque mode (writeTorqueCommand) evaluates tau_ff + kp (s_ref - s) +
// kd (s_dot_ref - s_dot), clamps it to the effort limit and passes it through the group's first-order
// torque lag (torque_bandwidth_hz). Joint friction (Coulomb smoothed over +-0.1 rad/s, plus viscous)
// is the Simbody plant's law. The sensors are the shared pipeline (sim/sensor_pipeline.hpp) on
// MuJoCo's truth; fall detection, foot slip and pushes follow the Simbody plant's definitions, so the
// two summaries compare. MuJoCo stays behind a pimpl: this header includes none of it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "model/robot_description.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simbody_plant.hpp"
#include "sim/simulated_robot.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::sim {

/// TOML table [sim.mujoco]: MuJoCo's own parameters. The engine-independent ones (period, gravity,
/// friction coefficient, servo defaults, fall thresholds) are [sim]'s (SimbodyPlantOptions).
struct MujocoOptions {
  /// Physics step [s]; [sim] period_s must be a whole multiple of it. The servos are explicit in
  /// their stiffness: a joint of inertia I about its axis is stable for kp < 4 I / h^2.
  double timestep_s = 0.001;
  std::string integrator = "euler";   ///< "euler" (semi-implicit), "implicit" (in velocity), "rk4"
  std::string cone = "pyramidal";     ///< friction cone: "pyramidal" or "elliptic"
  /// Soft contact: solref (time constant [s], damping ratio) and solimp (d_min, d_max, width [m]) of
  /// every sole sphere and the floor; MuJoCo's defaults. A stiffer contact needs a smaller step
  /// (MuJoCo's rule: time constant >= 2 timestep_s).
  double solref_timeconst_s = 0.02, solref_dampratio = 1.0;
  double solimp_dmin = 0.9, solimp_dmax = 0.95, solimp_width_m = 0.001;
  /// Radius [m] of the spheres placed at the sole rectangles' corners (their lowest points lie on the
  /// rectangle's plane, so the sole plane is where the Simbody plant's contact points are).
  double sole_sphere_radius_m = 0.002;
  int solver_iterations = 100;        ///< MuJoCo's constraint solver iterations per step

  static std::vector<std::string> configKeys();
  /// Reads and validates [sim.mujoco]; `period_s` is [sim]'s (the step must divide it).
  static MujocoOptions fromConfig(const io::ConfigTable& table, double period_s);
};

/// What the MuJoCo model became (`telewalk model check`): counts and the total mass against the
/// URDF's (the robot description's model).
struct MujocoModelReport {
  int n_bodies = 0, n_geoms = 0, n_joints = 0, nq = 0, nv = 0, n_contact_spheres = 0, n_motors = 0;
  double mass_kg = 0, urdf_mass_kg = 0;
  std::vector<std::string> body_names;
};

class MujocoRobot final : public SimulatedRobot {
 public:
  /// Builds the MuJoCo model from `robot` (URDF and robot TOML). Keeps a reference to nothing of
  /// `robot`. Throws io::ConfigError: MuJoCo's own compile message at the robot TOML's [robot] urdf
  /// key; a terrain MuJoCo does not support yet at [plant.terrain]; an option MuJoCo cannot take.
  MujocoRobot(const model::RobotDescription& robot, const SimbodyPlantOptions& sim, const MujocoOptions& options,
              const PlantSetup& setup = {});
  ~MujocoRobot() override;

  /// The URDF text MuJoCo compiles for `robot` (for inspection and the tests).
  static std::string modelText(const model::RobotDescription& robot, const MujocoOptions& options,
                               const PlantSetup& setup = {});

  void reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) override;
  int nJoints() const override;
  bool read(io::RobotMeasurement& m) override;
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) override;
  bool supportsTorqueCommands() const override { return true; }
  bool writeTorqueCommand(const io::JointTorqueCommand& command) override;
  void waitForNextCycle() override;
  double periodSeconds() const override;
  std::string describe() const override;
  void integrateWithinPeriod(double t_s) override;
  double cycleStartTime() const override;
  bool hasFallen() const override;

  const FallState& fallState() const override;
  double time() const override;
  double integrationWallSeconds() const override;
  Eigen::Isometry3d trueBasePose() const override;
  Eigen::Vector3d trueComVelocity() const override;
  double plantMass() const override;
  std::vector<AppliedPush> appliedPushes() const override;
  const FootSlip& footSlip() const override;
  void push(const Eigen::Vector3d& force_W, double duration_s) override;

  /// True centre of mass [m] in W and the vertical ground force [N] on each foot (left, right) now.
  Eigen::Vector3d trueComPosition() const;
  Eigen::Vector2d trueNormalForces() const;
  /// Height [m] of MuJoCo's ground (its boxes' top faces) under (x, y) in W, by a vertical ray cast; for
  /// checking the terrain against TerrainOptions::height.
  double groundHeightByRay(double x, double y) const;
  /// Physics steps taken since reset.
  long steps() const;
  /// The joint torques [N m] applied at the last physics step (servo or torque command, after limits
  /// and lag, before friction).
  const Eigen::VectorXd& appliedJointTorques() const;
  /// Servo gains per joint, as used (as SimbodyPlant::servoKp / servoKd).
  const Eigen::VectorXd& servoKp() const;
  const Eigen::VectorXd& servoKd() const;
  MujocoModelReport report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace telewalk::sim
