// The foot stabilizer (issue 14) on hand-made measurements: the desired wrench distribution reproduces
// the desired ZMP, each correction moves in the direction that relieves the measured error and stays
// within its bounds, early and late touchdowns change the swing foot's height as specified, the
// feed-forward velocities are the derivatives of the corrections, and the TOML table is validated.
#include <gtest/gtest.h>

#include <cmath>

#include "control/foot_stabilizer.hpp"
#include "io/config.hpp"

namespace telewalk::control {
namespace {

constexpr double kWeight = 324.0;  // N, about the iCub's m g
constexpr double kDt = 0.01;

// Both soles flat at y = +-0.08, yawed by `yaw`, in planned contact; the wrenches are members.
struct Bench {
  io::Wrench w[2] = {io::Wrench::Zero(), io::Wrench::Zero()};
  FootStabilizerInput in;
  SoleTarget out[2];
  explicit Bench(double yaw = 0.0) {
    for (int f = 0; f < 2; ++f) {
      in.wrench[f] = &w[f];
      in.planned[f].X_WSole = Eigen::Isometry3d::Identity();
      in.planned[f].X_WSole.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      in.planned[f].X_WSole.translation() =
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0.0, f == 0 ? 0.08 : -0.08, 0.0);
    }
  }
  // Normal force fz with its CoP at (x, y) in the sole frame: tau_x = y fz, tau_y = -x fz.
  void load(int f, double fz, double x = 0.0, double y = 0.0) { w[f] << 0, 0, fz, y * fz, -x * fz, 0; }
};

trajectory::SoleBox box() { return trajectory::SoleBox::mirrored({-0.02, 0.05, -0.045, 0.05}); }

FootStabilizerOptions quiet() {
  FootStabilizerOptions o;  // the shipped defaults, leaks off where a test isolates one mechanism
  o.min_force_n = 20.0;
  return o;
}

TEST(FootStabilizer, DesiredCopsReproduceTheDesiredZmpInDoubleSupport) {
  for (double yaw : {0.0, 0.7}) {
    FootStabilizer st(quiet(), box(), kWeight);
    Bench b(yaw);
    b.load(0, 160);
    b.load(1, 160);
    const Eigen::Rotation2Dd R(yaw);
    for (const Eigen::Vector2d& p_F : {Eigen::Vector2d(0.015, 0.0), Eigen::Vector2d(0.02, 0.04), Eigen::Vector2d(0.0, -0.07)}) {
      b.in.zmp_desired_W = R * p_F;
      st.update(b.in, kDt, b.out);
      // (1 - alpha) c_l + alpha c_r in W is the desired ZMP (inside both boxes' reach here).
      Eigen::Vector2d p = Eigen::Vector2d::Zero();
      for (int f = 0; f < 2; ++f) {
        const Eigen::Vector3d c = b.in.planned[f].X_WSole * Eigen::Vector3d(st.foot(f).cop_desired_S.x(), st.foot(f).cop_desired_S.y(), 0);
        p += (f == 0 ? 1.0 - st.alpha() : st.alpha()) * c.head<2>();
      }
      EXPECT_LT((p - b.in.zmp_desired_W).norm(), 1e-9) << "yaw " << yaw << " zmp " << p_F.transpose();
      EXPECT_NEAR(st.foot(0).fz_desired_n + st.foot(1).fz_desired_n, 320.0, 1e-9);
      EXPECT_NEAR(st.foot(1).fz_desired_n, st.alpha() * 320.0, 1e-9);
    }
    // Closer to the right foot: more of the weight on it.
    b.in.zmp_desired_W = R * Eigen::Vector2d(0.015, -0.06);
    st.update(b.in, kDt, b.out);
    EXPECT_GT(st.alpha(), 0.8);
  }
}

TEST(FootStabilizer, SingleSupportPutsTheWholeForceAndTheZmpOnTheStanceFoot) {
  FootStabilizer st(quiet(), box(), kWeight);
  Bench b;
  b.in.planned[0].in_contact = false;
  b.in.planned[0].X_WSole.translation().z() = 0.01;
  b.load(1, 320, 0.01, 0.0);
  b.in.zmp_desired_W << 0.03, -0.07;
  st.update(b.in, kDt, b.out);
  EXPECT_DOUBLE_EQ(st.alpha(), 1.0);
  EXPECT_NEAR(st.foot(1).cop_desired_S.x(), 0.03, 1e-12);
  EXPECT_NEAR(st.foot(1).cop_desired_S.y(), 0.01, 1e-12);
  EXPECT_NEAR(st.foot(1).fz_desired_n, 320.0, 1e-9);
  // A ZMP outside the box is clamped into it.
  b.in.zmp_desired_W << 0.3, -0.07;
  st.update(b.in, kDt, b.out);
  EXPECT_NEAR(st.foot(1).cop_desired_S.x(), box().right.x_max, 1e-12);
}

TEST(FootStabilizer, AnkleAdmittanceTiltsTheFootAwayFromTheExcessTorqueWithinItsBounds) {
  FootStabilizerOptions o = quiet();
  o.ankle_time_constant_s = 60;  // nearly no leak: the tilt integrates the error
  FootStabilizer st(o, box(), kWeight);
  Bench b;
  b.in.planned[0].in_contact = false;  // right stance
  b.in.planned[0].X_WSole.translation().z() = 0.02;
  b.in.zmp_desired_W = (b.in.planned[1].X_WSole * Eigen::Vector3d(0.015, 0.0, 0.0)).head<2>();
  // The measured CoP 2 cm ahead of and 1 cm left of the desired one.
  b.load(1, kWeight, 0.035, 0.01);
  st.update(b.in, kDt, b.out);
  const Eigen::Vector2d tilt = st.foot(1).tilt_rad;
  // Expected first-step rates: gain * (fz / m g) * error, pitch negative (toe up), roll positive (left edge up).
  EXPECT_NEAR(tilt.y(), -o.ankle_pitch_gain * 0.02 * kDt, 1e-4 * kDt);
  EXPECT_NEAR(tilt.x(), o.ankle_roll_gain * 0.01 * kDt, 1e-4 * kDt);
  // The corrected sole: its toe (x axis) rises, its left edge (y axis) rises.
  EXPECT_GT((b.out[1].X_WSole.linear() * Eigen::Vector3d::UnitX()).z(), 0.0);
  EXPECT_GT((b.out[1].X_WSole.linear() * Eigen::Vector3d::UnitY()).z(), 0.0);
  // The swing foot is not regulated.
  EXPECT_FALSE(st.foot(0).regulated);
  EXPECT_TRUE(st.foot(1).regulated);
  // Held error: bounded by max_tilt, never faster than max_tilt_rate.
  double prev = tilt.y();
  for (int k = 0; k < 2000; ++k) {
    st.update(b.in, kDt, b.out);
    EXPECT_LE(std::abs(st.foot(1).tilt_rad.y() - prev), o.max_tilt_rate_rad_s * kDt + 1e-12);
    prev = st.foot(1).tilt_rad.y();
  }
  EXPECT_NEAR(st.foot(1).tilt_rad.y(), -o.max_tilt_rad, 1e-12);
  EXPECT_NEAR(st.foot(1).tilt_rad.x(), o.max_tilt_rad, 1e-12);
  // No error any more: the tilt returns to the plan with the time constant.
  o.ankle_time_constant_s = 0.5;
  FootStabilizer back(o, box(), kWeight);
  b.load(1, kWeight, 0.035, 0.0);
  for (int k = 0; k < 20; ++k) back.update(b.in, kDt, b.out);
  const double tilted = back.foot(1).tilt_rad.y();
  ASSERT_LT(tilted, -0.01);
  b.load(1, kWeight, 0.015, 0.0);  // the CoP where desired
  for (int k = 0; k < 50; ++k) back.update(b.in, kDt, b.out);  // one time constant
  EXPECT_NEAR(back.foot(1).tilt_rad.y() / tilted, std::exp(-1.0), 0.02);
}

TEST(FootStabilizer, ForceDifferenceControlRaisesTheOverloadedFoot) {
  FootStabilizerOptions o = quiet();
  FootStabilizer st(o, box(), kWeight);
  Bench b;
  b.in.zmp_desired_W << 0.015, 0.0;  // midway: each foot 50 %
  b.load(0, 220);
  b.load(1, 100);
  st.update(b.in, kDt, b.out);
  EXPECT_NEAR(st.alpha(), 0.5, 1e-12);
  // d(z_l - z_r)/dt = gain * ((f_l - f_r) - 0) / m g, half to each foot.
  const double rate = o.force_difference_gain * 120.0 / kWeight;
  EXPECT_NEAR(st.foot(0).height_offset_m, 0.5 * rate * kDt, 1e-12);
  EXPECT_NEAR(st.foot(1).height_offset_m, -0.5 * rate * kDt, 1e-12);
  EXPECT_NEAR(b.out[0].X_WSole.translation().z(), 0.5 * rate * kDt, 1e-12);
  // The feed-forward velocity is the derivative of the correction (the QP then tracks it exactly).
  double z_prev[2] = {b.out[0].X_WSole.translation().z(), b.out[1].X_WSole.translation().z()};
  for (int k = 0; k < 400; ++k) {
    st.update(b.in, kDt, b.out);
    for (int f = 0; f < 2; ++f) {
      const double z = b.out[f].X_WSole.translation().z();
      EXPECT_NEAR(b.out[f].V_WSole[2], (z - z_prev[f]) / kDt, 1e-9);
      z_prev[f] = z;
    }
  }
  // A held error saturates the offsets at their bound; the common height stays at the plan's.
  EXPECT_NEAR(st.foot(0).height_offset_m, o.max_height_offset_m, 1e-12);
  EXPECT_NEAR(st.foot(1).height_offset_m, -o.max_height_offset_m, 1e-12);
  // Balanced forces: nothing moves.
  FootStabilizer calm(o, box(), kWeight);
  b.load(0, 160);
  b.load(1, 160);
  for (int k = 0; k < 10; ++k) calm.update(b.in, kDt, b.out);
  EXPECT_NEAR(calm.foot(0).height_offset_m, 0.0, 1e-15);
  EXPECT_NEAR(calm.foot(1).height_offset_m, 0.0, 1e-15);
}

// Single support on the right, the left swinging down from a 2 cm apex at 0.1 m/s.
struct Swing : Bench {
  double z = 0.02;
  Swing() {
    in.planned[0].in_contact = false;
    load(1, kWeight);
    in.zmp_desired_W << 0.015, -0.08;
    in.sensed_contact[0] = false;
  }
  void descend() {
    z = std::max(0.0, z - 0.1 * kDt);
    in.planned[0].X_WSole.translation().z() = z;
    in.planned[0].V_WSole[2] = z > 0 ? -0.1 : 0.0;
  }
};

TEST(FootStabilizer, EarlyTouchdownStopsTheDescentWhereTheFootTouched) {
  FootStabilizer st(quiet(), box(), kWeight);
  Swing s;
  s.in.planned[0].X_WSole.translation().z() = s.z;  // the apex
  st.update(s.in, kDt, s.out);
  for (int k = 0; k < 5; ++k) {
    s.descend();
    st.update(s.in, kDt, s.out);
  }
  EXPECT_EQ(st.earlyTouchdowns(), 0);
  EXPECT_NEAR(s.out[0].X_WSole.translation().z(), s.z, 1e-12);  // both feet at the plan's level
  // The sensors see the left foot 1.5 cm above the planned ground.
  s.in.sensed_contact[0] = true;
  s.load(0, 60);
  s.descend();
  st.update(s.in, kDt, s.out);
  const double touched = s.out[0].X_WSole.translation().z();
  for (int k = 0; k < 10; ++k) {
    s.descend();
    st.update(s.in, kDt, s.out);
    EXPECT_NEAR(s.out[0].X_WSole.translation().z(), touched, 1e-12) << k;
    EXPECT_NEAR(s.out[0].V_WSole[2], 0.0, 1e-9);
  }
  EXPECT_GT(touched, 0.01);
  EXPECT_EQ(st.earlyTouchdowns(), 1);
  EXPECT_TRUE(st.foot(0).early_touchdown);
}

TEST(FootStabilizer, LateTouchdownKeepsLoweringABoundedDistanceUntilContact) {
  FootStabilizerOptions o = quiet();
  FootStabilizer st(o, box(), kWeight);
  Swing s;
  s.in.planned[0].X_WSole.translation().z() = s.z;
  st.update(s.in, kDt, s.out);
  while (s.z > 0) {
    s.descend();
    st.update(s.in, kDt, s.out);
  }
  // Planned touchdown, no force: lowering at the set speed.
  s.in.planned[0].in_contact = true;
  s.in.planned[0].V_WSole.setZero();
  st.update(s.in, kDt, s.out);
  EXPECT_EQ(st.lateTouchdowns(), 1);
  EXPECT_TRUE(st.foot(0).awaiting_touchdown);
  double z_prev = s.out[0].X_WSole.translation().z();
  for (int k = 0; k < 10; ++k) {
    st.update(s.in, kDt, s.out);
    const double z = s.out[0].X_WSole.translation().z();
    EXPECT_NEAR(z - z_prev, -o.late_touchdown_speed_mps * kDt, 1e-12) << k;
    z_prev = z;
  }
  // No ground at all: bounded by the depth.
  for (int k = 0; k < 200; ++k) st.update(s.in, kDt, s.out);
  EXPECT_NEAR(s.out[0].X_WSole.translation().z(), -o.late_touchdown_max_depth_m, 1e-12);
  // Contact: the lowering stops there (the force difference control takes over from that height).
  FootStabilizer st2(o, box(), kWeight);
  Swing s2;
  s2.in.planned[0].X_WSole.translation().z() = s2.z;
  st2.update(s2.in, kDt, s2.out);
  while (s2.z > 0) {
    s2.descend();
    st2.update(s2.in, kDt, s2.out);
  }
  s2.in.planned[0].in_contact = true;
  s2.in.planned[0].V_WSole.setZero();
  for (int k = 0; k < 30; ++k) st2.update(s2.in, kDt, s2.out);
  s2.in.sensed_contact[0] = true;
  st2.update(s2.in, kDt, s2.out);
  EXPECT_FALSE(st2.foot(0).awaiting_touchdown);
  const double landed = s2.out[0].X_WSole.translation().z();
  EXPECT_NEAR(landed, -30 * o.late_touchdown_speed_mps * kDt, 1e-9);
  st2.update(s2.in, kDt, s2.out);  // the left foot unloaded (0 N measured): no force control, no lowering
  EXPECT_NEAR(s2.out[0].X_WSole.translation().z(), landed, 1e-3);
}

TEST(FootStabilizer, SwingFootLandsAtTheStanceFootsLevel) {
  FootStabilizerOptions o = quiet();
  o.height_time_constant_s = 60;
  FootStabilizer st(o, box(), kWeight);
  // Double support with the right foot overloaded: the right foot rises, the left goes down.
  Bench b;
  b.in.zmp_desired_W << 0.015, 0.0;
  b.load(0, 100);
  b.load(1, 220);
  for (int k = 0; k < 50; ++k) st.update(b.in, kDt, b.out);
  const double left = st.foot(0).height_offset_m, right = st.foot(1).height_offset_m;
  ASSERT_LT(left, -0.001);
  ASSERT_GT(right, 0.001);
  // The left lifts off and swings (up to a 2 cm apex, then down): it lands at the right's offset.
  Swing s;
  s.z = 0.0;
  for (int k = 0; k < 20; ++k) {
    s.z += 0.001;
    s.in.planned[0].X_WSole.translation().z() = s.z;
    s.in.planned[0].V_WSole[2] = 0.1;
    st.update(s.in, kDt, s.out);
  }
  EXPECT_NEAR(st.foot(0).height_offset_m, left, 1e-4);  // rising: the lift-off offset is kept
  while (s.z > 0) {
    s.descend();
    st.update(s.in, kDt, s.out);
  }
  EXPECT_NEAR(st.foot(0).height_offset_m, st.foot(1).height_offset_m, 1e-12);
}

TEST(FootStabilizer, DisabledPassesThePlanThrough) {
  FootStabilizerOptions o = quiet();
  o.enabled = false;
  FootStabilizer st(o, box(), kWeight);
  Bench b;
  b.load(0, 250, 0.05, 0.02);
  b.load(1, 70, -0.01, 0.0);
  b.in.planned[1].V_WSole << 0.1, 0, 0, 0, 0, 0.2;
  for (int k = 0; k < 20; ++k) st.update(b.in, kDt, b.out);
  for (int f = 0; f < 2; ++f) {
    EXPECT_TRUE(b.out[f].X_WSole.isApprox(b.in.planned[f].X_WSole));
    EXPECT_TRUE(b.out[f].V_WSole.isApprox(b.in.planned[f].V_WSole));
    EXPECT_EQ(st.foot(f).height_offset_m, 0.0);
  }
  EXPECT_NEAR(st.foot(0).cop_measured_S.x(), 0.05, 1e-12);  // still measured, for the telemetry
}

io::ConfigFile parse(const std::string& text) { return io::ConfigFile::parse(text, "stab.toml"); }

TEST(FootStabilizer, TableIsValidatedWithFileLineAndKey) {
  {
    const auto f = parse("[s]\nankle_pitch_gain = 4.0\nmax_tilt_deg = 3.0\n");
    const auto o = FootStabilizerOptions::fromConfig(f.root().table("s"));
    EXPECT_DOUBLE_EQ(o.ankle_pitch_gain, 4.0);
    EXPECT_NEAR(o.max_tilt_rad, 3.0 * M_PI / 180, 1e-15);
    EXPECT_DOUBLE_EQ(o.ankle_roll_gain, FootStabilizerOptions{}.ankle_roll_gain);
  }
  auto expectError = [](const std::string& text, const std::string& key, int line) {
    const auto f = parse(text);
    try {
      FootStabilizerOptions::fromConfig(f.root().table("s"));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), "s." + key) << e.what();
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(std::string(e.what()).find("stab.toml"), std::string::npos) << e.what();
    }
  };
  expectError("[s]\nankle_pich_gain = 4.0\n", "ankle_pich_gain", 2);
  expectError("[s]\n\nankle_pitch_gain = -1.0\n", "ankle_pitch_gain", 3);
  expectError("[s]\nmax_tilt_deg = 45.0\n", "max_tilt_deg", 2);
  expectError("[s]\nmax_height_offset_m = 0.01\nlate_touchdown_max_depth_m = 0.02\n", "late_touchdown_max_depth_m", 3);
  expectError("[s]\nenabled = 1\n", "enabled", 2);
}

}  // namespace
}  // namespace telewalk::control
