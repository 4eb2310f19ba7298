// The short walk with replanning and the DCM MPC on a worker thread (issue 16). Its own executable,
// run serially: the worker's solutions age with the machine's load, and beside other simulations
// (ctest -j2) the robot fell once at 3.7 s where alone it walked in every run.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "runtime/walk_run.hpp"

namespace telewalk::runtime {
namespace {

// Issue 16: the robot computer's arrangement on the simulated robot: replanning and the DCM MPC on
// a worker thread ([runtime] worker_thread), the loop never waiting for it.
TEST(WorkerWalk, ShortWalkWithThePlannerAndTheMpcOnAWorkerThread) {
  std::ifstream in(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replace = [&text](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("\"../models/icub/robot.toml\"", "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  replace("type = \"instantaneous\"", "type = \"mpc\"");
  replace("worker_thread = false", "worker_thread = true");
  WalkRunOptions opt;
  // Time-true, measured: with a worker the simulation is held to the wall clock, so a solution is as old
  // as its real computation. With ideal timing the simulation ran several times faster than real time
  // and the worker's solutions arrived that many times older; beside other simulations the robot fell.
  opt.timing_override = "measured";
  opt.config = std::filesystem::temp_directory_path() /
               ("telewalk_walk_worker_test_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(opt.config) << text;
  const WalkSummary s = runWalk(opt);
  std::filesystem::remove(opt.config);
  std::printf("worker walk: final error %.4f m, oldest MPC solution %ld cycles, %ld fallback cycles, %ld of %ld "
              "cycles behind the wall clock, %ld deadline misses\n",
              s.final_position_error_m, s.worker.mpc.max_age_cycles, s.worker.mpc.fallback_cycles,
              s.timing.behind_wall_clock, s.timing.cycles, s.timing.deadline_misses);
  EXPECT_TRUE(s.timing.paced_to_wall_clock);
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  // Measured 2026-12-18, time-true (paced), load average about 3: 0.0179-0.0181 m in three runs, the
  // oldest solution applied 1 cycle old. With ideal timing it was 0.018-0.029 m, and 0.05-0.14 m before
  // issue 14's fixes: the bound had been raised from 0.1 to 0.2 m for those; 0.05 m is 2.8 x the measured.
  EXPECT_LT(s.final_position_error_m, 0.05);
  EXPECT_LT(s.worker.mpc.max_age_cycles, 50) << "a solution half the MPC's horizon old";
  EXPECT_EQ(s.qp_failures, 0);
  ASSERT_TRUE(s.worker_thread);
  EXPECT_GE(s.worker.plan_requests, 2);
  EXPECT_GE(s.worker.plans_installed, 2);
  EXPECT_EQ(s.worker.mpc.samples_posted, s.cycles);
  EXPECT_GE(s.worker.mpc.solutions_used, s.cycles * 9 / 10) << "the worker answers within the MPC's horizon";
}

}  // namespace
}  // namespace telewalk::runtime
