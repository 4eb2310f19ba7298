// Issue 24: the scripted short walk with the torque-level whole-body layer ([whole_body] mode = "torque"
// through --whole-body) on the realistic Simbody plant in joint torque mode, iCub and ergoCub: no fall,
// the scenario completed near its goal, no QP failure, the commanded torques and friction inside their
// limits, inequality work in the QP (which the velocity layer barely has); and the same walk through the
// command line with the torque summary.
#include <gtest/gtest.h>

#include "apps/cli_support.hpp"
#include "runtime/walk_run.hpp"

namespace telewalk::runtime {
namespace {

WalkSummary torqueWalk(const char* robot_toml) {
  WalkRunOptions opt;
  opt.timing_override = "ideal";  // deterministic; the time-true torque walk is the README's campaign/command
  opt.whole_body_override = "torque";
  opt.config = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  opt.robot = robot_toml;
  return runWalk(opt);
}

TEST(TorqueWalk, IcubWalksTheShortWalkOnJointTorques) {
  const WalkSummary s = torqueWalk(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  EXPECT_EQ(s.whole_body_mode, "torque");
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  // Measured 2026-12-21 (ideal timing, deterministic): 6 steps, final error 0.023 m / 0.52 deg, 284 of 834
  // solves with active inequalities (max 18), torques up to 0.80 of their limits. Bounds ~2-3 x.
  EXPECT_EQ(s.steps, 6);
  EXPECT_LT(s.final_position_error_m, 0.06);
  EXPECT_LT(s.final_yaw_error_deg, 1.5);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_EQ(s.qp_solves, s.cycles);
  EXPECT_GT(s.qp_with_active_inequalities, s.qp_solves / 6);  // the velocity layer: 18 of 834
  EXPECT_GE(s.qp_max_active_inequalities, 8);
  EXPECT_GT(s.torque_limit_ratio_max, 0.1);
  EXPECT_LE(s.torque_limit_ratio_max, 1.0 + 1e-6);
  EXPECT_LE(s.friction_ratio_max, 1.0 + 1e-6);
}

TEST(TorqueWalk, ErgocubWalksTheShortWalkOnJointTorques) {
  const WalkSummary s = torqueWalk(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  // Measured 2026-12-21: 7 steps, final error 0.052 m / 0.61 deg, median 4 active inequalities per solve.
  EXPECT_LT(s.final_position_error_m, 0.12);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_GT(s.qp_with_active_inequalities, s.qp_solves / 2);
  EXPECT_LE(s.torque_limit_ratio_max, 1.0 + 1e-6);
  EXPECT_LE(s.friction_ratio_max, 1.0 + 1e-6);
}

TEST(TorqueWalk, TheCommandLineSaysWhichLayerAndRefusesAnUnknownOne) {
  const auto ok = testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR
                                       "/config/walk_short.toml --timing ideal --whole-body torque");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("torque whole-body layer"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("torque layer         commanded torques up to"), std::string::npos) << ok.out;
  const auto bad = testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --whole-body force");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--whole-body"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace telewalk::runtime
