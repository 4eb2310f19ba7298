// The two-thread arrangement allocates nothing per cycle on either thread (issue 16): the loop's
// step() (sampling the MPC, handing over, installing plans) and the worker's serveWorker() (replanning,
// the MPC's QP). The worker here is the test's own thread so that it can count its allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "control/ideal_robot.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::control {
namespace {

TEST(ControlWorkerAlloc, NeitherThreadAllocates) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  auto options = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  options.layers.control.type = SimplifiedModelController::Type::Mpc;
  const double dt = options.layers.trajectory.control_period_s;
  WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  IdealRobot ideal(robot, dt);
  ctl.reset(ideal.measurement());
  std::atomic<std::uint32_t> doorbell{0};
  ctl.runOnWorker(&doorbell, 0.02);
  std::atomic<bool> stop{false}, counting{false};
  std::atomic<std::size_t> worker_allocations{0};
  std::atomic<long> worker_jobs{0};
  // Lockstep with the loop (issue 29): the worker publishes the doorbell value up to which it has
  // nothing left to do, and the loop waits for it before its next cycle. The handover is then the
  // same on any load; a wall-clock sleep for "the worker's share of the period" was not, and on a
  // loaded machine the worker missed samples and the counts below failed.
  std::atomic<std::uint32_t> served{doorbell.load()};
  std::thread worker([&] {
    while (!stop.load()) {
      const std::uint32_t ring = doorbell.load();
      testing::AllocationCounter counter;
      const bool worked = ctl.serveWorker();
      if (counting.load()) worker_allocations += counter.count();
      if (worked) {
        ++worker_jobs;
        continue;
      }
      served.store(ring);
      served.notify_one();
      doorbell.wait(ring);
    }
  });
  auto waitForWorker = [&] {
    const std::uint32_t ring = doorbell.load();
    for (std::uint32_t s = served.load(); s != ring; s = served.load()) served.wait(s);
  };
  Eigen::VectorXd q_ref(robot.model.nJoints());
  std::size_t loop_allocations = 0;
  auto run = [&](int cycles, bool command) {
    for (int k = 0; k < cycles; ++k) {
      testing::AllocationCounter counter;
      if (command && k == 0) ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), ideal.measurement().time_s);
      ctl.step(ideal.measurement(), q_ref);
      loop_allocations += counter.count();
      ideal.apply(q_ref, ctl.telemetry().feet_contact);
      waitForWorker();
    }
  };
  run(20, false);  // first solves size the solvers' workspaces
  loop_allocations = 0;
  counting = true;
  run(150, true);
  run(150, true);  // a replan while walking, on top of a pending plan
  counting = false;
  stop = true;
  doorbell.fetch_add(1);
  doorbell.notify_one();
  worker.join();
  const WorkerStats s = ctl.workerStats();
  std::printf("plans installed %ld of %ld requested; MPC solutions used %ld of %ld posted, %ld fallback; %ld jobs\n",
              s.plans_installed, s.plan_requests, s.mpc.solutions_used, s.mpc.samples_posted, s.mpc.fallback_cycles,
              worker_jobs.load());
  EXPECT_EQ(loop_allocations, 0u);
  EXPECT_EQ(worker_allocations.load(), 0u);
  // In lockstep every request is served before the next cycle (measured 2026-12-21, the same on every
  // run and under two CPU hogs: 2 of 2 plans, 319 of 320 MPC solutions, 1 fallback). The jobs: one per
  // MPC sample, plus one per plan request that the worker picked up alone (setCommand rings the
  // doorbell before step posts the cycle's sample): 320 in the normal build, 321 under ASan.
  EXPECT_EQ(s.plan_requests, 2);
  EXPECT_EQ(s.plans_installed, 2);
  EXPECT_EQ(s.mpc.samples_posted, 320);
  EXPECT_EQ(s.mpc.solutions_used, s.mpc.samples_posted - 1) << "only the first sample has no solution yet";
  EXPECT_EQ(s.mpc.fallback_cycles, 1);
  EXPECT_GE(worker_jobs.load(), s.mpc.samples_posted);
  EXPECT_LE(worker_jobs.load(), s.mpc.samples_posted + s.plan_requests);
  EXPECT_TRUE(ctl.telemetry().walking);
}

}  // namespace
}  // namespace telewalk::control
