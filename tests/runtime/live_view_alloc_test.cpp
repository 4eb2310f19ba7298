// The live view's part of the control cycle (LiveView::setLink + publish: frame, executed footsteps with
// their kinematics at touchdowns, the hand-over to the server) allocates nothing on the loop's thread,
// with a browser-like client streaming /events at the same time; a page's POST /estop then latches.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "runtime/live_view.hpp"
#include "solvers/registry.hpp"
#include "support/alloc_counter.hpp"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers parsed after it.
#include <httplib.h>

namespace telewalk::runtime {
namespace {

TEST(LiveViewAlloc, PublishDoesNotAllocateWhileAClientStreams) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
  control::WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  const double weight = robot.model.totalMass() * 9.81;
  m.left_foot_wrench << 0, 0, weight / 2, 0, 0, 0;
  m.right_foot_wrench = m.left_foot_wrench;
  ctl.reset(m);
  Eigen::VectorXd q_ref(robot.model.nJoints());
  const double dt = options.layers.trajectory.control_period_s;
  LiveView view(0, robot, "active-set", /*decimation=*/1);
  std::atomic<bool> stop{false};
  std::atomic<long> bytes{0};
  std::thread client([&] {
    httplib::Client cli("127.0.0.1", view.port());
    cli.set_read_timeout(5, 0);
    cli.Get("/events", [&](const char*, size_t n) {
      bytes += static_cast<long>(n);
      return !stop.load();
    });
  });
  // Wait until the client streams (its first bytes, the stream's hello), and at the end until it got
  // a frame: polled with a generous deadline, so that a loaded machine makes the test slower, not red.
  auto waitForBytesAbove = [&](long n) {
    for (int k = 0; k < 2000 && bytes.load() <= n; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return bytes.load();
  };
  const long hello = waitForBytesAbove(0);
  ASSERT_GT(hello, 0) << "the client never connected";
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::size_t allocations = 0;
  auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) {
      ctl.step(m, q_ref);
      {
        testing::AllocationCounter counter;
        view.setLink(0, static_cast<std::uint64_t>(k + 1), 1.0 + k, k, k, 0);
        view.publish(ctl, X_WB, m.joint_positions, m.time_s);
        allocations += counter.count();
      }
      m.time_s += dt;
      m.joint_positions = q_ref;
      const bool* on = ctl.telemetry().feet_contact;
      const int n_on = (on[0] ? 1 : 0) + (on[1] ? 1 : 0);
      m.left_foot_wrench[2] = on[0] ? weight / n_on : 0.0;
      m.right_foot_wrench[2] = on[1] ? weight / n_on : 0.0;
      std::this_thread::sleep_for(std::chrono::microseconds(500));  // let the server's threads run
    }
  };
  run(20);
  ctl.setCommand(trajectory::PlannerCommand::goal(0.5, 0.0), m.time_s);
  run(300);
  EXPECT_GT(waitForBytesAbove(hello), hello) << "no frame reached the client";
  stop = true;
  client.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(view.executedFootsteps(), 4) << "touchdowns while walking: the kinematics path ran";
  EXPECT_FALSE(view.estopRequested());
  httplib::Client cli("127.0.0.1", view.port());
  const auto r = cli.Post("/estop", "{\"estop\": true}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(view.estopRequested());
}

}  // namespace
}  // namespace telewalk::runtime
