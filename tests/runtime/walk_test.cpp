// A shortened scripted walk (about six steps) on the Simbody iCub: it does not fall, completes the
// scenario, ends near its goal, and the summary's fields are filled and consistent.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "runtime/walk_run.hpp"
#include "apps/cli_support.hpp"

namespace telewalk::runtime {
namespace {

TEST(Walk, ShortWalkCompletesWithoutFalling) {
  WalkRunOptions opt;
  // The bounds below were measured with the robot waiting for the controller; time-true runs are
  // tested in time_true_walk_test.cpp (issue 30).
  opt.timing_override = "ideal";
  opt.config = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  opt.log = std::filesystem::temp_directory_path() / "telewalk_walk_test.mat";
  const auto wall0 = std::chrono::steady_clock::now();
  const WalkSummary s = runWalk(opt);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  EXPECT_EQ(s.solver, "active-set");
  // Measured 2026-12-18 (ideal timing, deterministic): 6 steps, 0.538 m walked (the mid-feet point's
  // path, sway included), final error 0.021 m / 0.28 deg, CoM RMS 7.8 mm, feet RMS 4.3 mm, drift 4.6 mm.
  // Bounds: about 2.5 x the measured errors.
  EXPECT_EQ(s.steps, 6);
  EXPECT_NEAR(s.distance_walked_m, 0.54, 0.03);
  EXPECT_LT(s.final_position_error_m, 0.05);
  EXPECT_LT(s.final_yaw_error_deg, 1.0);
  EXPECT_LT(s.plan_final_error_m, 0.05);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_EQ(s.qp_solves, s.cycles);
  // The scripted reaching takes an arm joint to its limit now and then (9 of 834 solves when added):
  // the QP's inequality work is counted from the solver's working set.
  EXPECT_GT(s.qp_with_active_inequalities, 0);
  EXPECT_LT(s.qp_with_active_inequalities, s.qp_solves / 2);
  EXPECT_GE(s.qp_max_active_inequalities, 1);
  EXPECT_LE(s.qp_max_active_inequalities, 26);
  EXPECT_LT(s.com_rms_m, 0.02);
  EXPECT_LT(s.feet_rms_m, 0.011);
  EXPECT_GT(s.hand_position_rms_m[0], 0.0);
  // The QP is part of the cycle: its time below the cycle's (a cycle timer that missed the QP fails).
  EXPECT_GT(s.qp_time_us.p50, 0.0);
  EXPECT_LT(s.qp_time_us.p50, s.cycle_time_us.p50);
  EXPECT_LT(s.qp_time_us.max, s.cycle_time_us.max);
  // The plant's integration time is part of this test's wall time, and not all of it (the controller
  // runs too): 0.336 wall s per simulated s measured, run wall time 2-3 s.
  EXPECT_GT(s.real_time_factor * s.simulated_s, 0.0);
  EXPECT_LT(s.real_time_factor * s.simulated_s, wall_s);
  EXPECT_NEAR(s.simulated_s, s.cycles * s.period_s, 1e-6);
  // Issue 14: the realistic plant, the estimate against the truth, contacts and CoP from the sensors.
  EXPECT_EQ(s.plant_profile, "realistic");
  // +-10 % per body, seeded: the totals differ, by much less than 10 % (the bodies' errors average).
  EXPECT_NEAR(s.model_mass_kg, 33.06, 1e-6);  // the URDF's links
  EXPECT_GT(std::abs(s.plant_mass_kg - s.model_mass_kg), 1e-3);
  EXPECT_LT(std::abs(s.plant_mass_kg - s.model_mass_kg), 0.05 * s.model_mass_kg);
  EXPECT_LT(s.estimate_drift_max_m, 0.012);
  EXPECT_GE(s.sensor_contact_switches, s.plan_contact_switches);
  for (int f = 0; f < 2; ++f) {
    EXPECT_GT(s.cop_margin_min_m[f], -0.01) << f;  // sensor noise and bias only outside the sole
    EXPECT_LT(s.cop_margin_min_m[f], 0.05) << f;
  }
  // The log opens in scipy with one row per cycle.
  ASSERT_TRUE(std::filesystem::exists(opt.log));
  const std::string cmd = "/usr/bin/python3 -c \"import scipy.io as s, sys; d = s.loadmat(sys.argv[1]); "
                          "sys.exit(0 if d['com_measured'].shape == (" + std::to_string(s.cycles) +
                          ", 3) and d['joints_measured'].shape[1] == 26 else 1)\" " + opt.log.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  std::filesystem::remove(opt.log);
}

TEST(Walk, JsonSummaryFromTheCommandLine) {
  const auto r = testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(testing::isJsonObject(r.out)) << r.out;
  for (const char* key : {"\"fell\":false", "\"distance_walked_m\"", "\"final_position_error_m\"", "\"steps\"",
                          "\"com_rms_m\"", "\"feet_rms_m\"", "\"left_hand_position_rms_m\"", "\"qp_solve_time_us\"",
                          "\"qp_failures\":0", "\"cycle_time_us\"", "\"real_time_factor\"",
                          "\"plant_profile\":\"realistic\"", "\"base_estimator\":\"imu-kinematics\"",
                          "\"estimate_drift_max_m\"", "\"foot_slip_path_m\"", "\"sensor_contact_switches\"",
                          "\"left_cop_margin_min_m\"", "\"right_cop_near_edge_share\"", "\"qp_with_active_inequalities\"",
                          "\"qp_max_active_inequalities\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace telewalk::runtime
