#include "sim/sensor_pipeline.hpp"

#include <algorithm>
#include <cmath>

namespace telewalk::sim {

double Rng::gaussian(double sigma) {
  if (sigma == 0) return 0;
  constexpr double kPi = 3.14159265358979323846;
  const double u1 = 1.0 - uniform(), u2 = uniform();  // Box-Muller
  return sigma * std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
}

SensorPipeline::SensorPipeline(const PlantProfile& profile, int n_joints, double gravity_mps2)
    : profile_(profile), gravity_mps2_(gravity_mps2) {
  truth_.joint_positions = Eigen::VectorXd::Zero(n_joints);
  truth_.joint_velocities = Eigen::VectorXd::Zero(n_joints);
  samples_.resize(static_cast<std::size_t>(profile.latency_cycles) + 1);
  for (io::RobotMeasurement& m : samples_) {
    m.joint_positions = Eigen::VectorXd::Zero(n_joints);
    m.joint_velocities = Eigen::VectorXd::Zero(n_joints);
    m.true_joint_positions = Eigen::VectorXd::Zero(n_joints);
  }
}

void SensorPipeline::restart() {
  // The seed's stream starts again; biases first, then the samples' noise.
  const PlantProfile& p = profile_;
  rng_ = Rng(p.seed ^ 0x5e4504ULL);
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 6; ++k) ft_bias_[f][k] = rng_.symmetric(k < 3 ? p.force_torque.force_bias_n : p.force_torque.torque_bias_nm);
  for (int k = 0; k < 3; ++k) gyro_bias_[k] = rng_.symmetric(p.imu.gyro_bias_radps);
  for (int k = 0; k < 3; ++k) accel_bias_[k] = rng_.symmetric(p.imu.accel_bias_mps2);
  imu_hold_ = io::Imu{};
  next_imu_s_ = truth_.time_s;
  newest_ = 0;
  takeSample(samples_[0]);
  for (std::size_t k = 1; k < samples_.size(); ++k) samples_[k] = samples_[0];
}

void SensorPipeline::sample() {
  newest_ = (newest_ + 1) % static_cast<int>(samples_.size());
  takeSample(samples_[static_cast<std::size_t>(newest_)]);
}

// One sensor sample of truth_, noise and bias included. The draws keep one order (joints: position then
// velocity noise; feet: six axes each; IMU: orientation, gyroscope, accelerometer), so a seed names one
// noise stream.
void SensorPipeline::takeSample(io::RobotMeasurement& m) {
  const PlantProfile& p = profile_;
  const SensorTruth& t = truth_;
  m.time_s = t.time_s;
  for (int j = 0; j < t.joint_positions.size(); ++j) {
    m.true_joint_positions[j] = t.joint_positions[j];
    double q = t.joint_positions[j] + rng_.gaussian(p.encoders.position_noise_rad);
    if (p.encoders.resolution_rad > 0) q = std::round(q / p.encoders.resolution_rad) * p.encoders.resolution_rad;
    m.joint_positions[j] = q;
    m.joint_velocities[j] = t.joint_velocities[j] + rng_.gaussian(p.encoders.velocity_noise_radps);
  }
  // Foot wrenches, as a six-axis sensor at the sole would measure them.
  io::Wrench* out[2] = {&m.left_foot_wrench, &m.right_foot_wrench};
  for (int f = 0; f < 2; ++f) {
    io::Wrench& w = *out[f];
    w = t.sole_wrench_S[f];
    for (int k = 0; k < 6; ++k) {
      const double range = k < 3 ? p.force_torque.force_range_n : p.force_torque.torque_range_nm;
      const double noise = rng_.gaussian(k < 3 ? p.force_torque.force_noise_n : p.force_torque.torque_noise_nm);
      w[k] = std::clamp(w[k] + ft_bias_[f][k] + noise, -range, range);
    }
  }
  // The IMU: a new sample when its period has passed, else the last one again.
  if (p.imu.enabled && m.time_s >= next_imu_s_ - 1e-9) {
    const Eigen::Matrix3d R_WB = t.X_WB.linear();
    Eigen::Vector3d noise;
    for (int k = 0; k < 3; ++k) noise[k] = rng_.gaussian(p.imu.orientation_noise_rad);
    const Eigen::Matrix3d R_noise =
        noise.norm() > 0 ? Eigen::AngleAxisd(noise.norm(), noise.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    imu_hold_.valid = true;
    imu_hold_.time_s = m.time_s;
    imu_hold_.orientation_WB = Eigen::Quaterniond(R_WB * R_noise).normalized();
    const Eigen::Vector3d g_W(0, 0, -gravity_mps2_);
    for (int k = 0; k < 3; ++k) noise[k] = rng_.gaussian(p.imu.gyro_noise_radps);
    imu_hold_.angular_velocity_B = R_WB.transpose() * t.angular_velocity_W + gyro_bias_ + noise;
    for (int k = 0; k < 3; ++k) noise[k] = rng_.gaussian(p.imu.accel_noise_mps2);
    imu_hold_.specific_force_B = R_WB.transpose() * (t.origin_acceleration_W - g_W) + accel_bias_ + noise;
    next_imu_s_ = p.imu.rate_hz > 0 ? std::max(next_imu_s_ + 1.0 / p.imu.rate_hz, m.time_s + 1e-9) : m.time_s;
  }
  m.imu = imu_hold_;
  m.has_ground_truth = true;
  m.true_X_WB = t.X_WB;
}

void SensorPipeline::read(io::RobotMeasurement& m) const {
  // The sample latency_cycles old (the ring holds latency + 1); its truth is of when it was taken.
  const std::size_t n = samples_.size();
  const io::RobotMeasurement& src = samples_[(static_cast<std::size_t>(newest_) + 1) % n];
  // Every field; the vectors keep their storage when already sized (no allocation after the first read).
  m = src;
}

}  // namespace telewalk::sim
