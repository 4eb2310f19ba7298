// Issue 14: the DCM MPC on the Simbody robot. The scripted short walk (config/walk_short.toml, realistic
// plant: +-10 % inertial mismatch, sensor noise and bias, one cycle of latency, joint friction) with
// `[dcm_controller] type = "mpc"` (in the loop), beside the same walk with the instantaneous law: no
// fall, the desired ZMP inside the support polygon every cycle without clipping, and its change from
// one cycle to the next (chatter) of the instantaneous law's size. Without the MPC's ZMP weight
// (zmp_weight = 0, as before issue 14) the same walk measured an RMS change of 21.2 mm against 7.4 mm.
#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

#include "apps/cli_support.hpp"
#include "runtime/walk_run.hpp"

namespace telewalk::runtime {
namespace {

WalkSummary shortWalk(const std::string& dcm_controller) {
  std::string t = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  const auto replace = [&t](const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
  };
  replace("\"../models/icub/robot.toml\"", "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  replace("type = \"instantaneous\"", "type = \"" + dcm_controller + "\"");
  WalkRunOptions opt;
  // The bounds below were measured with the robot waiting for the controller; time-true runs are
  // tested in time_true_walk_test.cpp (issue 30).
  opt.timing_override = "ideal";
  opt.config = std::filesystem::temp_directory_path() /
               ("telewalk_mpc_walk_" + dcm_controller + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(opt.config) << t;
  const WalkSummary s = runWalk(opt);
  std::filesystem::remove(opt.config);
  std::printf("%-13s profile %s: fell %d, completed %d, final error %.3f m, drift %.4f m; desired ZMP clipped in %ld "
              "of %ld cycles (max %.4f m), outside the polygon %.2e m, change per cycle RMS %.4f m, max %.4f m "
              "(%.4f m at switches); MPC QP p50 %.1f us, p99 %.1f us, %ld failures in %ld\n",
              dcm_controller.c_str(), s.plant_profile.c_str(), s.fell, s.scenario_completed, s.final_position_error_m,
              s.estimate_drift_final_m, s.zmp.clipped_cycles, s.zmp.cycles, s.zmp.max_clip_m, s.zmp.max_violation_m,
              s.zmp.rms_step_m, s.zmp.max_step_m, s.zmp.max_step_switch_m, s.mpc_qp_time_us.p50, s.mpc_qp_time_us.p99,
              s.mpc_failures, s.mpc_solves);
  return s;
}

TEST(MpcWalk, ShortWalkWithTheMpcUnderTheRealisticPlant) {
  const WalkSummary mpc = shortWalk("mpc");
  const WalkSummary inst = shortWalk("instantaneous");
  for (const WalkSummary* s : {&mpc, &inst}) {
    EXPECT_EQ(s->plant_profile, "realistic");
    EXPECT_FALSE(s->fell) << s->fall_reason << " at " << s->fall_time_s;
    EXPECT_TRUE(s->scenario_completed);
    // Measured 2026-12-21: 0.020 m (MPC), 0.021 m (instantaneous); bound 2.5x (issue 29: was 0.1 m).
    EXPECT_LT(s->final_position_error_m, 0.05);
    EXPECT_EQ(s->qp_failures, 0);
    EXPECT_EQ(s->zmp.cycles, s->cycles);
  }
  EXPECT_EQ(mpc.dcm_controller, "mpc");
  EXPECT_EQ(inst.dcm_controller, "instantaneous");
  // Every cycle's QP solved in the loop, none on the instantaneous fallback.
  EXPECT_EQ(mpc.mpc_solves, mpc.cycles);
  EXPECT_EQ(mpc.mpc_failures, 0);
  EXPECT_GT(mpc.mpc_qp_time_us.p50, 0.0);
  EXPECT_EQ(inst.mpc_solves, 0);
  // The MPC's ZMP is inside the support polygon at t as the QP gave it: nothing to clip.
  EXPECT_EQ(mpc.zmp.clipped_cycles, 0);
  EXPECT_LE(mpc.zmp.max_clip_m, 1e-9);
  EXPECT_LE(mpc.zmp.max_violation_m, 1e-9);
  EXPECT_LE(inst.zmp.max_violation_m, 1e-9);
  // Chatter: measured 8.8 mm RMS against 7.4 mm (21.2 mm before the ZMP weight). The largest single
  // changes (6.1 cm at 4.87 s, the instantaneous law's 5.6 cm at 3.29 s) follow the measured DCM.
  EXPECT_GT(mpc.zmp.step_cycles, mpc.cycles / 2);
  EXPECT_LT(mpc.zmp.rms_step_m, 0.012);
  EXPECT_LT(mpc.zmp.rms_step_m, 1.5 * inst.zmp.rms_step_m);
  EXPECT_LT(mpc.zmp.max_step_m, 0.09);
  EXPECT_LT(mpc.zmp.max_step_switch_m, 0.03);
}

}  // namespace
}  // namespace telewalk::runtime
