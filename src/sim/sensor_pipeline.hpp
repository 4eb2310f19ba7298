#pragma once
// The simulated robot's sensors, independent of the engine that integrates its dynamics: the engine
// states the truth of the current instant in plain Eigen (SensorTruth), the pipeline turns it into what a
// real robot's sensors would report (io::RobotMeasurement): quantised noisy encoders, biased noisy
// clipped F/T sensors at the soles, a base IMU at its own rate with bias and noise, and a latency of
// whole control cycles. The Simbody plant and the MuJoCo robot share it, so that with the same profile
// and seed both see the same noise stream on their own truth.
//
// Nothing allocates after construction: the ring of samples is sized by the profile's latency, every
// vector by the joint count.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "io/robot_interface.hpp"
#include "sim/plant_profile.hpp"

namespace telewalk::sim {

/// Seeded, platform-independent random numbers: mt19937_64 is fully specified by the standard; the
/// distributions are written here (the standard's are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double symmetric(double bound) { return bound * (2 * uniform() - 1); }    // [-bound, bound)
  double gaussian(double sigma);

 private:
  std::mt19937_64 g_;
};

/// The true state of the robot at one instant, as an engine computes it. Sized by the pipeline's
/// constructor (SensorPipeline::truth()); the engine overwrites the values before each sample.
struct SensorTruth {
  double time_s = 0;
  Eigen::VectorXd joint_positions;   ///< s [rad or m], controller joint order
  Eigen::VectorXd joint_velocities;  ///< s_dot [rad/s or m/s]
  /// Wrench of the ground on each foot (left, right) in its sole frame S, torque about the sole origin.
  io::Wrench sole_wrench_S[2] = {io::Wrench::Zero(), io::Wrench::Zero()};
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();           ///< base pose
  Eigen::Vector3d angular_velocity_W = Eigen::Vector3d::Zero();      ///< of the base [rad/s], in W
  Eigen::Vector3d origin_acceleration_W = Eigen::Vector3d::Zero();   ///< of the base origin [m/s^2], in W
};

class SensorPipeline {
 public:
  /// `profile`: encoders, F/T, IMU, latency and seed. `gravity_mps2`: the engine's (the accelerometer
  /// measures a - g).
  SensorPipeline(const PlantProfile& profile, int n_joints, double gravity_mps2);

  /// The engine's scratch truth, sized for n_joints: fill it, then call restart() or sample().
  SensorTruth& truth() { return truth_; }

  /// Starts the sensors again from truth() (a reset of the robot): the seed's stream restarts, biases
  /// are drawn first, then the first sample's noise; the latency ring is filled with that sample.
  void restart();
  /// Takes a sample of truth() as the newest of the ring (the oldest drops out).
  void sample();
  /// The sample latency_cycles old, with the truth of when it was taken. `m`'s vectors are resized on
  /// the first read only.
  void read(io::RobotMeasurement& m) const;

 private:
  void takeSample(io::RobotMeasurement& m);

  PlantProfile profile_;
  double gravity_mps2_;
  SensorTruth truth_;
  Rng rng_{1};
  std::vector<io::RobotMeasurement> samples_;  // ring of latency + 1
  int newest_ = 0;
  io::Wrench ft_bias_[2];
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  io::Imu imu_hold_;
  double next_imu_s_ = 0;
};

}  // namespace telewalk::sim
