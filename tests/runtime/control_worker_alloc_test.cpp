// The two-thread arrangement allocates nothing per cycle on either thread (issue 16): the loop's
// step() (sampling the MPC, handing over, installing plans) and the worker's serveWorker() (replanning,
// the MPC's QP). The worker here is the test's own thread so that it can count its allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "control/ideal_robot.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::control {
namespace {

TEST(ControlWorkerAlloc, NeitherThreadAllocates) {
  ASSERT_TRUE(testing::AllocationCounter::enabled());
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
  std::thread worker([&] {
    std::uint32_t seen = doorbell.load();
    while (!stop.load()) {
      testing::AllocationCounter counter;
      const bool worked = ctl.serveWorker();
      if (counting.load()) worker_allocations += counter.count();
      if (worked) {
        ++worker_jobs;
        continue;
      }
      doorbell.wait(seen);
      seen = doorbell.load();
    }
  });
  Eigen::VectorXd q_ref(robot.model.nJoints());
  std::size_t loop_allocations = 0;
  auto run = [&](int cycles, bool command) {
    for (int k = 0; k < cycles; ++k) {
      testing::AllocationCounter counter;
      if (command && k == 0) ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), ideal.measurement().time_s);
      ctl.step(ideal.measurement(), q_ref);
      loop_allocations += counter.count();
      ideal.apply(q_ref, ctl.telemetry().feet_contact);
      std::this_thread::sleep_for(std::chrono::microseconds(300));  // the worker's share of the period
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
  EXPECT_EQ(loop_allocations, 0u);
  EXPECT_EQ(worker_allocations.load(), 0u);
  EXPECT_GE(s.plans_installed, 2);
  EXPECT_GT(s.mpc.solutions_used, 250);
  EXPECT_GT(worker_jobs.load(), 50) << "samples it did not reach in time were replaced by newer ones";
  EXPECT_TRUE(ctl.telemetry().walking);
}

}  // namespace
}  // namespace telewalk::control
