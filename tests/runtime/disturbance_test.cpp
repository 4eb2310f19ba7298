// Issue 14: the scripted short walk (config/walk_short.toml: about six steps, 0.5 m) under the realistic
// plant profile (+-10 % inertial mismatch, sensor noise and bias, one cycle of latency, joint friction)
// with one disturbance each, from [plant.terrain] / [plant.pushes.*]: the robot must not fall, must
// finish the scenario near its goal, and the base estimate must stay within 4 cm of the truth. Each
// disturbance is strong enough to fail: a push several times larger does fall, and the step up does
// without the foot stabilizer (checked last).
#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

#include "runtime/walk_run.hpp"
#include "apps/cli_support.hpp"

namespace telewalk::runtime {
namespace {

// config/walk_short.toml with `plant_tables` added under [plant], written to a private temp file.
std::filesystem::path shortWalkWith(const std::string& name, const std::string& plant_tables,
                                    const std::string& replace_from = "", const std::string& replace_to = "") {
  std::string t = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  t.replace(t.find("\"../models/icub/robot.toml\""), 27, "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  const auto sim = t.find("\n[sim]\n");
  EXPECT_NE(sim, std::string::npos);
  t.insert(sim + 1, plant_tables + "\n");
  if (!replace_from.empty()) {
    const auto p = t.find(replace_from);
    EXPECT_NE(p, std::string::npos) << replace_from;
    t.replace(p, replace_from.size(), replace_to);
  }
  const auto path = std::filesystem::temp_directory_path() /
                    ("telewalk_disturbance_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  return path;
}

WalkSummary walk(const std::string& name, const std::string& plant_tables, const std::string& from = "",
                 const std::string& to = "") {
  WalkRunOptions opt;
  // The bounds below were measured with the robot waiting for the controller; time-true runs are
  // tested in time_true_walk_test.cpp (issue 30).
  opt.timing_override = "ideal";
  opt.config = shortWalkWith(name, plant_tables, from, to);
  const WalkSummary s = runWalk(opt);
  std::filesystem::remove(opt.config);
  std::printf("%-22s profile %s: fell %d%s, completed %d, final error %.3f m / %.1f deg, drift %.4f m (max %.4f), "
              "sensor contact switches %ld (plan %ld), QP failures %ld\n",
              name.c_str(), s.plant_profile.c_str(), s.fell, s.fell ? (" at " + std::to_string(s.fall_time_s)).c_str() : "",
              s.scenario_completed, s.final_position_error_m, s.final_yaw_error_deg, s.estimate_drift_final_m,
              s.estimate_drift_max_m, s.sensor_contact_switches, s.plan_contact_switches, s.qp_failures);
  return s;
}

void expectSurvived(const WalkSummary& s) {
  EXPECT_EQ(s.plant_profile, "realistic");
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  // Bounds from the measured walks with a stated margin (issue 29; measured 2026-12-21 over the
  // surviving disturbances below: final error 0.005-0.031 m, yaw 0.0-2.4 deg, drift max 0.0044-0.0152 m):
  // about 2x the worst. The drift bound, once raised from 0.03 to 0.04 m (3 deg down then measured
  // 3.1 cm), is back at 0.03 m: the load-shared anchor of the estimator brought it to 1.4 cm.
  EXPECT_LT(s.final_position_error_m, 0.06);
  EXPECT_LT(s.final_yaw_error_deg, 5.0);
  EXPECT_LT(s.estimate_drift_max_m, 0.03);
  EXPECT_GT(s.sensor_contact_switches, 0);
}

TEST(Disturbance, RealisticProfileAlone) { expectSurvived(walk("realistic", "")); }

TEST(Disturbance, ModelMismatchOtherSeeds) {
  // +-10 % on every body's mass, CoM and inertia: three more plants.
  for (int seed : {1, 2, 3}) expectSurvived(walk("mismatch_seed" + std::to_string(seed), "", "# seed = 14 ", "seed = " + std::to_string(seed) + " #"));
}

TEST(Disturbance, NoiseAndOneCycleLatencyWithoutMismatch) {
  const WalkSummary s = walk("noise_latency", "[plant.model_mismatch]\nmass_ratio = 0.0\ncom_ratio = 0.0\ninertia_ratio = 0.0\n");
  expectSurvived(s);
}

TEST(Disturbance, SlopeUpThreeDegrees) {
  expectSurvived(walk("slope_up", "[plant.terrain]\nslope_deg = 3.0\nslope_start_m = 0.15\n"));
}

TEST(Disturbance, SlopeDownThreeDegrees) {
  expectSurvived(walk("slope_down", "[plant.terrain]\nslope_deg = -3.0\nslope_start_m = 0.15\n"));
}

TEST(Disturbance, SoftGround) {
  expectSurvived(walk("soft_ground", "[plant.terrain]\nstiffness_npm = 2e4\ndamping_nspm = 500.0\n"));
}

TEST(Disturbance, FrictionHalf) {
  expectSurvived(walk("friction_0.5", "[plant.terrain]\nfriction_coefficient = 0.5\n"));
}

// Single support on the right foot from about 1.7 s to 2.0 s (the left foot swings first).
TEST(Disturbance, SidewaysPushInSingleSupport) {
  for (const char* dir : {"90.0", "-90.0"})
    expectSurvived(walk(std::string("push_side_") + dir,
                        std::string("[plant.pushes.side]\ntime_s = 1.75\nimpulse_ns = 4.0\nduration_s = 0.1\ndirection_deg = ") + dir + "\n"));
}

TEST(Disturbance, ForwardPushWhileWalking) {
  expectSurvived(walk("push_forward", "[plant.pushes.forward]\ntime_s = 2.5\nimpulse_ns = 6.0\nduration_s = 0.1\n"));
}

// Issue 15: pushes triggered by the support phase the plant's contact forces show (the campaign's
// single / double support bisection). The plan has double support from the start of walking (1.0 s)
// and the first single support from about 1.7 s to 2.0 s (above).
TEST(Disturbance, PhasePushesStartInTheirSupportPhase) {
  const WalkSummary s = walk("push_phases",
                             "[plant.pushes.ss]\ntime_s = 1.2\nimpulse_ns = 1.0\nat_phase = \"single\"\n"
                             "[plant.pushes.ds]\ntime_s = 1.2\nimpulse_ns = 1.0\nat_phase = \"double\"\n");
  expectSurvived(s);
  ASSERT_EQ(s.pushes_applied.size(), 2u);
  for (const auto& [name, t] : s.pushes_applied) {
    std::printf("push %s at %.3f s\n", name.c_str(), t);
    if (name == "ds") {
      EXPECT_NEAR(t, 1.2, 0.011);
    } else {
      EXPECT_EQ(name, "ss");
      EXPECT_GT(t, 1.6);
      EXPECT_LT(t, 2.0);
    }
  }
}

// A 1.5 cm step up and down at 0.25 m (the campaign's step_up): the feet land early on the step up and
// late on the step down, and the feet straddle the edge on the way (heel on one level, toe on the
// other). The foot stabilizer ([walking_controller.foot_stabilizer]) must see and handle touchdowns.
TEST(Disturbance, StepUpOneAndAHalfCentimetres) {
  const WalkSummary s = walk("step_up", "[plant.terrain]\nstep_height_m = 0.015\nstep_distance_m = 0.25\n");
  expectSurvived(s);
  EXPECT_GT(s.early_touchdowns, 0);
}

TEST(Disturbance, StepDownOneAndAHalfCentimetres) {
  const WalkSummary s = walk("step_down", "[plant.terrain]\nstep_height_m = -0.015\nstep_distance_m = 0.25\n");
  expectSurvived(s);
  EXPECT_GT(s.late_touchdowns, 0);
}

TEST(Disturbance, StepUpIsAFallWithoutFootStabilisation) {
  // The step tests above can fail: with the stabilizer off (the feet follow the plan rigidly) the
  // robot falls on the same step.
  const WalkSummary s = walk("step_up_unstabilized", "[plant.terrain]\nstep_height_m = 0.015\nstep_distance_m = 0.25\n",
                             "[walking_controller.foot_stabilizer]  # foot-level stabilisation (src/control/foot_stabilizer.hpp); gains per share of m g\nenabled = true",
                             "[walking_controller.foot_stabilizer]\nenabled = false");
  EXPECT_TRUE(s.fell);
  EXPECT_EQ(s.early_touchdowns, 0);
}

TEST(Disturbance, AMuchLargerPushIsAFall) {
  // The pass criteria above can fail: five times the sideways push throws the robot over.
  const WalkSummary s = walk("push_side_x5", "[plant.pushes.side]\ntime_s = 1.75\nimpulse_ns = 20.0\nduration_s = 0.1\ndirection_deg = -90.0\n");
  EXPECT_TRUE(s.fell);
}

}  // namespace
}  // namespace telewalk::runtime
