#include "sim/plant_profile.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/config.hpp"

namespace telewalk::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

// The built-in profiles. `realistic`: iCub-class sensors (14-bit joint encoders, strain-gauge F/T
// sensors with a few newtons of offset, a 100 Hz IMU), +-10 % inertial mismatch, one cycle of latency.
PlantProfile builtInProfile(const std::string& name) {
  PlantProfile p;
  p.name = name;
  if (name == "ideal") return p;
  p.seed = 14;
  p.mismatch = {0.10, 0.10, 0.10};
  p.encoders = {2 * kPi / 16384, 1e-4, 0.01};
  p.force_torque = {0.5, 0.02, 2.0, 0.05, 1500.0, 50.0};
  p.imu = {true, 100.0, 0.2 * kDegToRad, 0.01, 0.005, 0.05, 0.05};
  p.latency_cycles = 1;
  p.joint_friction = true;
  p.reflected_inertia = true;
  p.torque_bandwidth = true;
  return p;
}

}  // namespace

PlantProfile PlantProfile::fromConfig(const io::ConfigTable& t, const std::string& name) {
  using io::Range;
  t.rejectUnknownKeys({"profile", "seed", "latency_cycles", "joint_friction", "reflected_inertia", "torque_bandwidth", "model_mismatch", "encoders",
                       "force_torque", "imu", "terrain", "pushes"});
  PlantProfile p = builtInProfile(name);
  p.seed = static_cast<std::uint64_t>(t.getInt("seed", static_cast<std::int64_t>(p.seed), Range{0, 9.0e15}));
  p.latency_cycles = static_cast<int>(t.getInt("latency_cycles", p.latency_cycles, Range{0, 2}));
  p.joint_friction = t.getBool("joint_friction", p.joint_friction);
  p.reflected_inertia = t.getBool("reflected_inertia", p.reflected_inertia);
  p.torque_bandwidth = t.getBool("torque_bandwidth", p.torque_bandwidth);
  if (auto m = t.optionalTable("model_mismatch")) {
    m->rejectUnknownKeys({"mass_ratio", "com_ratio", "inertia_ratio"});
    p.mismatch.mass_ratio = m->getDouble("mass_ratio", p.mismatch.mass_ratio, Range{0, 0.5});
    p.mismatch.com_ratio = m->getDouble("com_ratio", p.mismatch.com_ratio, Range{0, 0.5});
    p.mismatch.inertia_ratio = m->getDouble("inertia_ratio", p.mismatch.inertia_ratio, Range{0, 0.5});
  }
  if (auto e = t.optionalTable("encoders")) {
    e->rejectUnknownKeys({"resolution_rad", "position_noise_rad", "velocity_noise_radps"});
    p.encoders.resolution_rad = e->getDouble("resolution_rad", p.encoders.resolution_rad, Range{0, 0.01});
    p.encoders.position_noise_rad = e->getDouble("position_noise_rad", p.encoders.position_noise_rad, Range{0, 0.01});
    p.encoders.velocity_noise_radps = e->getDouble("velocity_noise_radps", p.encoders.velocity_noise_radps, Range{0, 1});
  }
  if (auto f = t.optionalTable("force_torque")) {
    f->rejectUnknownKeys({"force_noise_n", "torque_noise_nm", "force_bias_n", "torque_bias_nm", "force_range_n",
                          "torque_range_nm"});
    ForceTorqueOptions& o = p.force_torque;
    o.force_noise_n = f->getDouble("force_noise_n", o.force_noise_n, Range{0, 50});
    o.torque_noise_nm = f->getDouble("torque_noise_nm", o.torque_noise_nm, Range{0, 5});
    o.force_bias_n = f->getDouble("force_bias_n", o.force_bias_n, Range{0, 50});
    o.torque_bias_nm = f->getDouble("torque_bias_nm", o.torque_bias_nm, Range{0, 5});
    o.force_range_n = f->getDouble("force_range_n", o.force_range_n, Range{1, 1e9, true, false});
    o.torque_range_nm = f->getDouble("torque_range_nm", o.torque_range_nm, Range{0.1, 1e9, true, false});
  }
  if (auto i = t.optionalTable("imu")) {
    i->rejectUnknownKeys({"enabled", "rate_hz", "orientation_noise_deg", "gyro_noise_radps", "gyro_bias_radps",
                          "accel_noise_mps2", "accel_bias_mps2"});
    ImuOptions& o = p.imu;
    o.enabled = i->getBool("enabled", o.enabled);
    o.rate_hz = i->getDouble("rate_hz", o.rate_hz, Range{0, 1e4});
    o.orientation_noise_rad = i->getDouble("orientation_noise_deg", o.orientation_noise_rad / kDegToRad, Range{0, 10}) * kDegToRad;
    o.gyro_noise_radps = i->getDouble("gyro_noise_radps", o.gyro_noise_radps, Range{0, 1});
    o.gyro_bias_radps = i->getDouble("gyro_bias_radps", o.gyro_bias_radps, Range{0, 1});
    o.accel_noise_mps2 = i->getDouble("accel_noise_mps2", o.accel_noise_mps2, Range{0, 10});
    o.accel_bias_mps2 = i->getDouble("accel_bias_mps2", o.accel_bias_mps2, Range{0, 10});
  }
  return p;
}

double TerrainOptions::height(double x, double y) const {
  double h = 0;
  if (slope_deg != 0) {
    const double a = slope_direction_deg * kDegToRad;
    const double d = x * std::cos(a) + y * std::sin(a) - slope_start_m;
    if (d > 0) h += d * std::tan(slope_deg * kDegToRad);
  }
  if (step_height_m != 0) {
    const double a = step_direction_deg * kDegToRad;
    if (x * std::cos(a) + y * std::sin(a) >= step_distance_m) h += step_height_m;
  }
  return h;
}

Eigen::Vector3d TerrainOptions::normal(double x, double y) const {
  if (slope_deg == 0) return Eigen::Vector3d::UnitZ();
  const double a = slope_direction_deg * kDegToRad;
  if (x * std::cos(a) + y * std::sin(a) - slope_start_m <= 0) return Eigen::Vector3d::UnitZ();
  const double s = std::tan(slope_deg * kDegToRad);
  return Eigen::Vector3d(-s * std::cos(a), -s * std::sin(a), 1.0).normalized();
}

TerrainOptions TerrainOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  t.rejectUnknownKeys({"slope_deg", "slope_direction_deg", "slope_start_m", "step_height_m", "step_direction_deg",
                       "step_distance_m", "stiffness_npm", "damping_nspm", "friction_coefficient"});
  TerrainOptions o;
  o.slope_deg = t.getDouble("slope_deg", o.slope_deg, Range{-15, 15});
  o.slope_direction_deg = t.getDouble("slope_direction_deg", o.slope_direction_deg, Range{-360, 360});
  o.slope_start_m = t.getDouble("slope_start_m", o.slope_start_m, Range{0, 100});
  o.step_height_m = t.getDouble("step_height_m", o.step_height_m, Range{-0.1, 0.1});
  o.step_direction_deg = t.getDouble("step_direction_deg", o.step_direction_deg, Range{-360, 360});
  o.step_distance_m = t.getDouble("step_distance_m", o.step_distance_m, Range{0.15, 100});
  o.stiffness_npm = t.getDouble("stiffness_npm", o.stiffness_npm, Range{1e2, 1e8});
  o.damping_nspm = t.getDouble("damping_nspm", 0.0, Range{0, 1e6});
  if (!t.has("damping_nspm")) o.damping_nspm = -1;
  o.friction_coefficient = t.getDouble("friction_coefficient", 0.0, Range{0.05, 5});
  if (!t.has("friction_coefficient")) o.friction_coefficient = -1;
  return o;
}

PushOptions PushOptions::fromConfig(const io::ConfigTable& t, const std::string& name) {
  using io::Range;
  t.rejectUnknownKeys({"time_s", "impulse_ns", "duration_s", "direction_deg", "body", "at_phase"});
  PushOptions p;
  p.name = name;
  p.time_s = t.getDouble("time_s", Range{0, 3600});
  p.impulse_ns = t.getDouble("impulse_ns", Range{0, 100});
  p.duration_s = t.getDouble("duration_s", p.duration_s, Range{1e-3, 5});
  p.direction_deg = t.getDouble("direction_deg", p.direction_deg, Range{-360, 360});
  p.body = t.getString("body", "");
  p.body_file = t.fileName();
  p.body_line = t.lineOf("body");
  const std::string phase = t.getChoice("at_phase", "any", {"any", "single", "double"});
  p.at_phase = phase == "single" ? PushOptions::Phase::Single
               : phase == "double" ? PushOptions::Phase::Double
                                   : PushOptions::Phase::Any;
  return p;
}

PlantSetup PlantSetup::fromConfig(const io::ConfigTable& root) {
  PlantSetup s;
  const auto t = root.optionalTable("plant");
  if (!t) return s;  // no [plant]: the ideal plant on flat ground
  const std::string name = t->getChoice("profile", "realistic", {"realistic", "ideal"});
  s.profile = PlantProfile::fromConfig(*t, name);
  if (auto terrain = t->optionalTable("terrain")) s.terrain = TerrainOptions::fromConfig(*terrain);
  if (auto pushes = t->optionalTable("pushes"))
    for (const std::string& k : pushes->keys()) s.pushes.push_back(PushOptions::fromConfig(pushes->table(k), k));
  return s;
}

}  // namespace telewalk::sim
