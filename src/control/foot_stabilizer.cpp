#include "control/foot_stabilizer.hpp"

#include <algorithm>
#include <cmath>

#include "io/config.hpp"

namespace telewalk::control {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

Eigen::Vector2d boxCentre(const trajectory::SoleRect& r) {
  return {0.5 * (r.x_min + r.x_max), 0.5 * (r.y_min + r.y_max)};
}

Eigen::Vector2d clampToBox(const Eigen::Vector2d& p, const trajectory::SoleRect& r) {
  return {std::clamp(p.x(), r.x_min, r.x_max), std::clamp(p.y(), r.y_min, r.y_max)};
}

// A point of W's ground plane in the sole frame of X_WS (flat plan poses: x, y of R_WS' (p - p_S)).
Eigen::Vector2d toSole(const Eigen::Isometry3d& X_WS, const Eigen::Vector2d& p_W) {
  const Eigen::Vector3d p(p_W.x(), p_W.y(), X_WS.translation().z());
  return (X_WS.linear().transpose() * (p - X_WS.translation())).head<2>();
}

Eigen::Vector2d toWorld(const Eigen::Isometry3d& X_WS, const Eigen::Vector2d& p_S) {
  return (X_WS * Eigen::Vector3d(p_S.x(), p_S.y(), 0.0)).head<2>();
}

double clampAbs(double v, double bound) { return std::clamp(v, -bound, bound); }

}  // namespace

FootStabilizerOptions FootStabilizerOptions::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"enabled", "ankle_roll_gain", "ankle_pitch_gain", "ankle_time_constant_s",
                       "max_tilt_deg", "max_tilt_rate_deg_s", "force_difference_gain", "height_time_constant_s",
                       "max_height_offset_m", "max_height_rate_mps", "landing_compliance", "late_touchdown_speed_mps",
                       "late_touchdown_max_depth_m", "min_force_n"});
  using io::Range;
  FootStabilizerOptions o;
  o.enabled = t.getBool("enabled", o.enabled);
  // Bounds: beyond them the loop (stiff servos, one cycle of latency) is unstable or the
  // corrections leave the foot's workspace; they are generous, not tuned values.
  o.ankle_roll_gain = t.getDouble("ankle_roll_gain", o.ankle_roll_gain, Range::between(0, 100));
  o.ankle_pitch_gain = t.getDouble("ankle_pitch_gain", o.ankle_pitch_gain, Range::between(0, 100));
  o.ankle_time_constant_s = t.getDouble("ankle_time_constant_s", o.ankle_time_constant_s, Range{0, 60, true, false});
  o.max_tilt_rad = kDegToRad * t.getDouble("max_tilt_deg", o.max_tilt_rad / kDegToRad, Range::between(0, 20));
  o.max_tilt_rate_rad_s =
      kDegToRad * t.getDouble("max_tilt_rate_deg_s", o.max_tilt_rate_rad_s / kDegToRad, Range{0, 1000, true, false});
  o.force_difference_gain = t.getDouble("force_difference_gain", o.force_difference_gain, Range::between(0, 2));
  o.height_time_constant_s = t.getDouble("height_time_constant_s", o.height_time_constant_s, Range{0, 60, true, false});
  o.max_height_offset_m = t.getDouble("max_height_offset_m", o.max_height_offset_m, Range::between(0, 0.1));
  o.max_height_rate_mps = t.getDouble("max_height_rate_mps", o.max_height_rate_mps, Range{0, 2, true, false});
  o.landing_compliance = t.getBool("landing_compliance", o.landing_compliance);
  o.late_touchdown_speed_mps =
      t.getDouble("late_touchdown_speed_mps", o.late_touchdown_speed_mps, Range{0, 1, true, false});
  o.late_touchdown_max_depth_m =
      t.getDouble("late_touchdown_max_depth_m", o.late_touchdown_max_depth_m, Range::between(0, 0.1));
  if (o.late_touchdown_max_depth_m > o.max_height_offset_m)
    t.fail("late_touchdown_max_depth_m", "must be at most max_height_offset_m (the offset bound would cut it)");
  o.min_force_n = t.getDouble("min_force_n", o.min_force_n, Range::positive());
  return o;
}

FootStabilizer::FootStabilizer(const FootStabilizerOptions& options, const trajectory::SoleBox& zmp_box,
                               double weight_n)
    : options_(options), box_(zmp_box), inv_weight_(weight_n > 0 ? 1.0 / weight_n : 0.0) {
  reset();
}

void FootStabilizer::reset() {
  for (int f = 0; f < 2; ++f) {
    state_[f] = FootStabilizerFootState{};
    was_contact_[f] = true;
    swing_peak_m_[f] = 0;
    swing_progress_[f] = 0;
    touchdown_height_m_[f] = 0;
  }
  alpha_ = 0.5;
  early_count_ = late_count_ = 0;
}

void FootStabilizer::update(const FootStabilizerInput& in, double dt_s, SoleTarget out[2]) {
  const FootStabilizerOptions& o = options_;
  const trajectory::SoleRect* box[2] = {&box_.left, &box_.right};
  const bool contact[2] = {in.planned[0].in_contact, in.planned[1].in_contact};

  // Desired distribution: alpha from the desired ZMP projected on the segment between the nominal
  // CoPs (box centres); each foot's desired CoP is its nominal one moved by the ZMP's offset from
  // that segment, so that (1 - alpha) c_l + alpha c_r is the desired ZMP while both stay in their boxes.
  Eigen::Vector2d nominal_W[2], target_W[2];
  for (int f = 0; f < 2; ++f) {
    nominal_W[f] = toWorld(in.planned[f].X_WSole, boxCentre(*box[f]));
    target_W[f] = nominal_W[f];
  }
  const Eigen::Vector2d& p = in.zmp_desired_W;
  if (contact[0] && contact[1]) {
    const Eigen::Vector2d d = nominal_W[1] - nominal_W[0];
    const double l2 = d.squaredNorm();
    alpha_ = l2 > 1e-12 ? std::clamp((p - nominal_W[0]).dot(d) / l2, 0.0, 1.0) : 0.5;
    const Eigen::Vector2d r = p - (nominal_W[0] + alpha_ * d);
    for (int f = 0; f < 2; ++f) target_W[f] = nominal_W[f] + r;
  } else if (contact[0] || contact[1]) {
    const int stance = contact[0] ? 0 : 1;
    alpha_ = stance == 1 ? 1.0 : 0.0;
    target_W[stance] = p;
  }
  double fz[2];
  for (int f = 0; f < 2; ++f) {
    const io::Wrench* w = in.wrench[f];
    fz[f] = w && std::isfinite((*w)[2]) ? (*w)[2] : 0.0;
  }
  const double fz_total = std::max(0.0, fz[0]) + std::max(0.0, fz[1]);
  for (int f = 0; f < 2; ++f) {
    FootStabilizerFootState& s = state_[f];
    const io::Wrench* w = in.wrench[f];
    s.fz_measured_n = fz[f];
    s.fz_desired_n = (f == 0 ? 1.0 - alpha_ : alpha_) * fz_total;
    s.cop_desired_S = clampToBox(toSole(in.planned[f].X_WSole, target_W[f]), *box[f]);
    s.loaded = fz[f] > o.min_force_n && w && w->allFinite();
    s.cop_measured_S = s.loaded ? Eigen::Vector2d(-(*w)[4] / fz[f], (*w)[3] / fz[f]) : Eigen::Vector2d::Zero();
    s.regulated = o.enabled && contact[f] && s.loaded && in.sensed_contact[f];
  }
  if (!o.enabled || !(dt_s > 0)) {
    for (int f = 0; f < 2; ++f) {
      out[f] = in.planned[f];
      was_contact_[f] = contact[f];
    }
    return;
  }

  // Ankle admittance: torque error about the sole's x and y at the measured normal force,
  // tau_x = y fz, tau_y = -x fz (the ground's torque about the sole origin).
  Eigen::Vector2d tilt_rate[2];
  for (int f = 0; f < 2; ++f) {
    FootStabilizerFootState& s = state_[f];
    Eigen::Vector2d rate = Eigen::Vector2d::Zero();
    if (s.regulated) {
      const Eigen::Vector2d e = s.cop_measured_S - s.cop_desired_S;
      rate.x() = o.ankle_roll_gain * inv_weight_ * fz[f] * e.y();
      rate.y() = -o.ankle_pitch_gain * inv_weight_ * fz[f] * e.x();
    }
    rate -= s.tilt_rad / o.ankle_time_constant_s;
    for (int i = 0; i < 2; ++i) rate[i] = clampAbs(rate[i], o.max_tilt_rate_rad_s);
    const Eigen::Vector2d before = s.tilt_rad;
    for (int i = 0; i < 2; ++i) s.tilt_rad[i] = clampAbs(s.tilt_rad[i] + rate[i] * dt_s, o.max_tilt_rad);
    tilt_rate[f] = (s.tilt_rad - before) / dt_s;
  }

  // Heights.
  const double z_before[2] = {state_[0].height_offset_m, state_[1].height_offset_m};
  double z[2] = {z_before[0], z_before[1]};
  for (int f = 0; f < 2; ++f) {
    FootStabilizerFootState& s = state_[f];
    if (was_contact_[f] && !contact[f]) {  // planned lift-off: a new swing
      swing_peak_m_[f] = 0;
      swing_progress_[f] = 0;
      s.early_touchdown = false;
      s.awaiting_touchdown = false;
    }
    if (!was_contact_[f] && contact[f]) {  // planned touchdown
      touchdown_height_m_[f] = z[f];
      s.awaiting_touchdown = o.landing_compliance && !in.sensed_contact[f];
      if (s.awaiting_touchdown) ++late_count_;
    }
    was_contact_[f] = contact[f];
  }
  const double leak = 1.0 / o.height_time_constant_s;
  if (contact[0] && contact[1]) {
    const bool awaiting = state_[0].awaiting_touchdown || state_[1].awaiting_touchdown;
    if (!awaiting && in.sensed_contact[0] && in.sensed_contact[1] && state_[0].loaded && state_[1].loaded) {
      // Raise the foot that carries more than its share: (f_l - f_r) - (f_l* - f_r*) > 0 lifts the left.
      const double e = (fz[0] - fz[1]) - (state_[0].fz_desired_n - state_[1].fz_desired_n);
      const double rate = clampAbs(o.force_difference_gain * inv_weight_ * e, o.max_height_rate_mps);
      z[0] += 0.5 * rate * dt_s;
      z[1] -= 0.5 * rate * dt_s;
    }
    if (!awaiting) {
      const double common = 0.5 * (z[0] + z[1]);
      const double dz = clampAbs(common * leak, o.max_height_rate_mps) * dt_s;
      z[0] -= dz;
      z[1] -= dz;
    }
    for (int f = 0; f < 2; ++f) {
      FootStabilizerFootState& s = state_[f];
      if (!s.awaiting_touchdown) continue;
      if (in.sensed_contact[f]) {
        s.awaiting_touchdown = false;
      } else {
        z[f] = std::max(z[f] - o.late_touchdown_speed_mps * dt_s, touchdown_height_m_[f] - o.late_touchdown_max_depth_m);
      }
    }
  } else if (contact[0] != contact[1]) {
    const int st = contact[0] ? 0 : 1, sw = 1 - st;
    z[st] -= clampAbs(z[st] * leak, o.max_height_rate_mps) * dt_s;
    if (o.landing_compliance) {
      const double z_plan = in.planned[sw].X_WSole.translation().z();
      const double vz_plan = in.planned[sw].V_WSole[2];
      swing_peak_m_[sw] = std::max(swing_peak_m_[sw], z_plan);
      // Past the apex (the plan's swing rises monotonically to it, then descends).
      const bool descending = swing_peak_m_[sw] > 1e-3 && z_plan < swing_peak_m_[sw];
      if (descending) {
        const double progress = std::clamp(1.0 - z_plan / swing_peak_m_[sw], 0.0, 1.0);
        if (in.sensed_contact[sw]) {
          // Early touchdown: hold the height where the foot touched (cancel the planned descent).
          if (!state_[sw].early_touchdown) ++early_count_;
          state_[sw].early_touchdown = true;
          z[sw] -= std::min(0.0, vz_plan) * dt_s;
        } else if (progress > swing_progress_[sw] && swing_progress_[sw] < 1.0) {
          // Land at the stance foot's level: the offset blends into the stance one over the descent.
          z[sw] += (z[st] - z[sw]) * (progress - swing_progress_[sw]) / (1.0 - swing_progress_[sw]);
        }
        swing_progress_[sw] = std::max(swing_progress_[sw], progress);
      }
    }
  }
  for (int f = 0; f < 2; ++f) {
    FootStabilizerFootState& s = state_[f];
    s.height_offset_m = clampAbs(z[f], o.max_height_offset_m);
    const double z_rate = (s.height_offset_m - z_before[f]) / dt_s;
    out[f] = in.planned[f];
    const Eigen::Matrix3d R_plan = in.planned[f].X_WSole.linear();
    out[f].X_WSole.translation().z() += s.height_offset_m;
    out[f].X_WSole.linear() = R_plan * (Eigen::AngleAxisd(s.tilt_rad.x(), Eigen::Vector3d::UnitX()) *
                                        Eigen::AngleAxisd(s.tilt_rad.y(), Eigen::Vector3d::UnitY()))
                                           .toRotationMatrix();
    out[f].V_WSole[2] += z_rate;
    out[f].V_WSole.tail<3>() += R_plan * Eigen::Vector3d(tilt_rate[f].x(), tilt_rate[f].y(), 0.0);
  }
}

}  // namespace telewalk::control
