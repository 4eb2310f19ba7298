#pragma once
// What makes the simulated robot differ from the controller's picture of it, from TOML: the plant
// profile (model mismatch, sensor models, measurement latency, actuator friction), the terrain and the
// scheduled pushes. Two profiles ship in config/plant_profiles.toml: `realistic` (the default of walk and
// demo) and `ideal` (the plant of before: the controller's model, perfect sensors, no latency).
//
// Walk and teleop configs select one in [plant]:
//   [plant]
//   profile = "realistic"             # a table of the profiles file
//   profiles = "plant_profiles.toml"  # relative to the config (default: this name beside the config)
//   seed = 14                         # optional: overrides the profile's seed
//   [plant.terrain]  ...              # TerrainOptions, field for field (default flat, rigid as [sim])
//   [plant.pushes.<name>] ...         # one PushOptions per table, any number
// Robot-specific actuator numbers (friction) stay in the robot TOML's [joint_groups.*]; the profile only
// says whether they are simulated. Every value is validated at load (io::ConfigError with file, line, key).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::sim {

/// Seeded per-link perturbation of the plant's inertial parameters: each body's mass, each CoM
/// coordinate and the rotational inertia are scaled by independent factors (1 + u), u uniform in
/// [-ratio, ratio]. The controller keeps the URDF's values, so the plant is a different robot.
struct ModelMismatchOptions {
  double mass_ratio = 0;     ///< e.g. 0.1 for +-10 %
  double com_ratio = 0;      ///< relative change of each CoM coordinate in the body frame
  double inertia_ratio = 0;  ///< scales the whole rotational inertia (stays positive definite)
};

/// Joint encoders: position quantised to `resolution_rad` after additive Gaussian noise; velocity with
/// its own noise (as a robot's velocity estimate from the encoder).
struct EncoderOptions {
  double resolution_rad = 0;       ///< 0: not quantised
  double position_noise_rad = 0;   ///< standard deviation
  double velocity_noise_radps = 0; ///< standard deviation
};

/// Six-axis force/torque sensors at the sole frames: bias (a constant per axis drawn once from
/// +-bias, uniform) plus Gaussian noise, clipped to the sensor's range.
struct ForceTorqueOptions {
  double force_noise_n = 0, torque_noise_nm = 0;  ///< standard deviations
  double force_bias_n = 0, torque_bias_nm = 0;    ///< bounds of the constant biases
  double force_range_n = 1e9, torque_range_nm = 1e9;  ///< saturation per axis
};

/// An IMU on the base link: orientation (R_WB with a small random rotation of noise), angular velocity
/// and specific force (linear acceleration minus gravity) in the base frame, each with a constant bias
/// and Gaussian noise, sampled at its own rate (held between samples, with the sample's timestamp).
struct ImuOptions {
  bool enabled = true;
  double rate_hz = 100;                 ///< samples per second (<= 0: every control cycle)
  double orientation_noise_rad = 0;     ///< per axis, standard deviation
  double gyro_noise_radps = 0, gyro_bias_radps = 0;
  double accel_noise_mps2 = 0, accel_bias_mps2 = 0;
};

struct PlantProfile {
  std::string name = "ideal";
  std::uint64_t seed = 1;
  ModelMismatchOptions mismatch;
  EncoderOptions encoders;
  ForceTorqueOptions force_torque;
  ImuOptions imu;
  int latency_cycles = 0;       ///< measurements are this many control cycles old (0..2)
  bool joint_friction = false;  ///< simulate the robot TOML's per-group Coulomb + viscous friction
  bool reflected_inertia = false;  ///< simulate the robot TOML's per-group motor reflected inertia
  /// Under torque commands: the robot TOML's per-group torque_bandwidth_hz (the joint torque loop's
  /// first-order lag); off, the commanded feed-forward torque acts at once.
  bool torque_bandwidth = false;

  /// Reads one profile table (all keys optional; absent values are the ideal's).
  static PlantProfile fromConfig(const io::ConfigTable& table, const std::string& name);
};

/// The ground. Heights are measured along z of W; the robot starts with its left sole at the origin.
///  - slope: flat up to `slope_start_m` along the direction `slope_direction_deg` (yaw in W, 0 = +x),
///    then a plane rising (positive deg) or falling at `slope_deg`;
///  - step: from `step_distance_m` along `step_direction_deg` on, the ground is `step_height_m` higher
///    (negative: a step down);
///  - soft ground: stiffness / damping per contact point replace [sim]'s when > 0; friction likewise.
struct TerrainOptions {
  double slope_deg = 0, slope_direction_deg = 0, slope_start_m = 0.2;
  double step_height_m = 0, step_direction_deg = 0, step_distance_m = 0.3;
  double stiffness_npm = 0, damping_nspm = -1;  ///< <= 0 / < 0: [sim]'s values
  double friction_coefficient = -1;             ///< < 0: [sim]'s value

  /// Ground height [m] under (x, y) in W and its upward unit normal.
  double height(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;
  bool isFlat() const { return slope_deg == 0 && step_height_m == 0; }
  static TerrainOptions fromConfig(const io::ConfigTable& table);
};

/// A push: a constant force of impulse / duration [N] on a body's centre of mass, horizontal along
/// `direction_deg` (yaw in W: 0 forward +x, 90 left +y), from `time_s` for `duration_s`.
/// With `at_phase`, the push starts at the first control cycle at or after `time_s` in which the
/// simulated robot is in that support phase (from the true contact forces, not the plan): `single`
/// when one foot carries no load at all, `double` when each foot carries at least 15 % of the weight.
/// A push whose phase never comes is not applied (SimbodyPlant::appliedPushes says when each was).
struct PushOptions {
  enum class Phase { Any, Single, Double };
  std::string name;
  double time_s = 0;
  Phase at_phase = Phase::Any;
  double impulse_ns = 0;
  double duration_s = 0.1;
  double direction_deg = 0;
  std::string body;  ///< a link of the robot (its merged body); empty: the floating base
  /// Where `body` was read: the plant checks it against the robot later and reports it there.
  std::string body_file;
  int body_line = 0;
  static PushOptions fromConfig(const io::ConfigTable& table, const std::string& name);
};

/// Everything [plant] of a walk or teleop config selects.
struct PlantSetup {
  PlantProfile profile;
  TerrainOptions terrain;
  std::vector<PushOptions> pushes;

  /// Reads [plant] of `root` (absent: the `realistic` profile of plant_profiles.toml beside the config's
  /// file if it exists, else the built-in ideal). Throws io::ConfigError.
  static PlantSetup fromConfig(const io::ConfigTable& root);
};

}  // namespace telewalk::sim
