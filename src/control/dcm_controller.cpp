#include "control/dcm_controller.hpp"

#include "io/config.hpp"

#include <algorithm>
#include <string>

namespace telewalk::control {

namespace {
Eigen::Vector2d readGains(const io::ConfigTable& t, std::string_view key, Eigen::Vector2d fallback, io::Range range,
                          const char* why) {
  if (!t.has(key)) return fallback;
  const auto v = t.getDoubleArray(key, 2);
  for (int i = 0; i < 2; ++i)
    if (!range.contains(v[i]))
      t.fail(key, std::string(key) + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) + ": expected a value " +
                      range.describe() + " (" + why + ")");
  return {v[0], v[1]};
}
}  // namespace

DcmController::Options DcmController::Options::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"type", "kp", "ki", "integral_limit", "saturate_zmp"});
  Options o;
  // At most 1e4 [1/s]: 1 / the shortest control period accepted (1e308 made the demanded ZMP infinite).
  o.kp = readGains(t, "kp", o.kp, io::Range{1.0, 1e4, true, false}, "the paper's stability condition Kp > I");
  o.ki = readGains(t, "ki", o.ki, io::Range::between(0.0, 1e4), "Ki >= 0");
  o.integral_limit = t.getDouble("integral_limit", o.integral_limit, io::Range::nonNegative());
  o.saturate_zmp = t.getBool("saturate_zmp", o.saturate_zmp);
  return o;
}

DcmController::DcmController(const Options& options, double control_period_s)
    : options_(options), dt_(control_period_s) {}

void DcmController::reset(const Eigen::Vector2d& zmp_W) {
  integral_.setZero();
  output_ = {};
  output_.zmp_W = output_.zmp_demanded_W = zmp_W;
}

const DcmControlOutput& DcmController::compute(const trajectory::DcmState& ref, const Eigen::Vector2d& dcm_W,
                                               double omega, const trajectory::SupportPolygon* polygon) {
  const Eigen::Vector2d e = dcm_W - ref.dcm;
  const Eigen::Vector2d u = ref.dcm - ref.dcm_velocity / omega + options_.kp.cwiseProduct(e) +
                            options_.ki.cwiseProduct(integral_);
  output_.zmp_demanded_W = u;
  output_.zmp_W = polygon ? polygon->project(u) : u;
  output_.saturated = polygon && (output_.zmp_W - u).squaredNorm() > 0.0;
  for (int i = 0; i < 2; ++i) {
    const double next = integral_[i] + e[i] * dt_;
    if (!output_.saturated || std::abs(next) < std::abs(integral_[i]))
      integral_[i] = std::clamp(next, -options_.integral_limit, options_.integral_limit);
  }
  output_.solver_ok = true;
  return output_;
}

const DcmControlOutput& DcmController::update(const DcmControlInput& in) {
  const trajectory::DcmState ref = in.plan->dcmAt(in.t_s);
  const trajectory::SupportPolygon* poly = nullptr;
  if (options_.saturate_zmp) {
    in.plan->supportPolygonAt(in.t_s, in.plan->options().feet.zmp_box, polygon_);
    poly = &polygon_;
  }
  return compute(ref, in.dcm_W, in.plan->omega(), poly);
}

}  // namespace telewalk::control
