// The robot computer's two-thread arrangement (issue 16) in wall time: replanning and the DCM MPC on
// a runtime::ControlWorker beside the loop, on the ideal robot paced at its period as on the robot.
// The walk happens, every plan reaches the loop, and the MPC's solutions come from the worker.
// Label `timing`, run serially (issue 29): how many solutions arrive in time depends on the machine's
// load; the handover's logic without wall time is control_worker_alloc_test's lockstep.
#include "runtime/control_worker.hpp"
#include "runtime/ideal_cycles.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "io/config.hpp"
#include "solvers/registry.hpp"

namespace telewalk::runtime {
namespace {

TEST(ControlWorker, IdealWalkWithPlannerAndMpcOnTheWorker) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  auto options = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
  options.layers.control.type = control::SimplifiedModelController::Type::Mpc;
  options.layers.trajectory.control_period_s = 0.005;
  IdealCycleOptions run_options;
  run_options.cycles = 700;  // 3.5 s, paced
  run_options.goal_every_s = 1.5;
  run_options.paced = true;
  run_options.worker = ControlWorkerOptions{};
  const IdealCycleRun run = runIdealCycles(robot, options, qp::makeSolver("active-set"), run_options);
  const control::WorkerStats& w = run.worker;
  std::printf("plans %ld/%ld installed (%ld stale); MPC %ld of %ld from the worker, %ld fallback, oldest %ld cycles; "
              "advance %.3f m; %ld late starts\n",
              w.plans_installed, w.plan_requests, w.plans_stale, w.mpc.solutions_used, w.mpc.samples_posted,
              w.mpc.fallback_cycles, w.mpc.max_age_cycles, run.planned_advance_m, run.late_starts);
  EXPECT_TRUE(w.on_worker);
  EXPECT_EQ(run.held, 0);
  // Goals at 0.25, 1.75 and 3.25 s. A loaded machine may delay the worker past a merge point: the
  // request is then counted stale and made again, so requests = installed + stale (+ one in flight).
  EXPECT_GE(w.plan_requests, 3);
  EXPECT_LE(w.plan_requests - w.plans_installed - w.plans_stale, 1);
  EXPECT_GE(w.plans_installed, 2);
  EXPECT_EQ(w.mpc.samples_posted, 700);
  EXPECT_GE(w.mpc.solutions_used, 600) << "the worker answers within the 1 s horizon";
  EXPECT_GT(run.planned_advance_m, 0.15) << "the plan moved: the walk happened";
}

}  // namespace
}  // namespace telewalk::runtime
