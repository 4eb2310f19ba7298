// The short walk with replanning and the DCM MPC on a worker thread (issue 16). Its own executable,
// run serially: the worker's solutions age with the machine's load, and beside other simulations
// (ctest -j2) the robot fell once at 3.7 s where alone it walked in every run.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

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
  // The bounds below were measured with the robot waiting for the controller; time-true runs are
  // tested in time_true_walk_test.cpp (issue 30).
  opt.timing_override = "ideal";
  opt.config = std::filesystem::temp_directory_path() / "telewalk_walk_worker_test.toml";
  std::ofstream(opt.config) << text;
  const WalkSummary s = runWalk(opt);
  std::filesystem::remove(opt.config);
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  // Less exact than the MPC in the loop (0.024 m): 0.05-0.14 m in five runs here, from the one-cycle
  // delay of the worker's ZMP plan on the realistic plant (see README "Two threads").
  EXPECT_LT(s.final_position_error_m, 0.2);
  EXPECT_EQ(s.qp_failures, 0);
  ASSERT_TRUE(s.worker_thread);
  EXPECT_GE(s.worker.plan_requests, 2);
  EXPECT_GE(s.worker.plans_installed, 2);
  EXPECT_EQ(s.worker.mpc.samples_posted, s.cycles);
  EXPECT_GE(s.worker.mpc.solutions_used, s.cycles * 9 / 10) << "the worker answers within the MPC's horizon";
}

}  // namespace
}  // namespace telewalk::runtime
