// The control cycle (odometry, trajectory, simplified model, whole-body QP) allocates nothing, standing
// and walking. The robot is replaced by perfect position tracking: the measured joints are the
// previous references, the feet in contact in the plan carry the weight.
#include <gtest/gtest.h>

#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::control {
namespace {

TEST(WalkingControllerAlloc, StepDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  const double weight = robot.model.totalMass() * 9.81;
  m.left_foot_wrench << 0, 0, weight / 2, 0, 0, 0;
  m.right_foot_wrench = m.left_foot_wrench;
  ctl.reset(m);
  Eigen::VectorXd q_ref(robot.model.nJoints());
  const double dt = options.layers.trajectory.control_period_s;
  std::size_t allocations = 0;
  int solved = 0;
  auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) {
      testing::AllocationCounter counter;
      solved += ctl.step(m, q_ref) ? 1 : 0;
      allocations += counter.count();
      m.time_s += dt;
      m.joint_velocities = (q_ref - m.joint_positions) / dt;
      m.joint_positions = q_ref;
      // The feet the plan has on the ground carry the weight (the contact detector reads these).
      const bool* on = ctl.telemetry().feet_contact;
      const int n_on = (on[0] ? 1 : 0) + (on[1] ? 1 : 0);
      m.left_foot_wrench[2] = on[0] ? weight / n_on : 0.0;
      m.right_foot_wrench[2] = on[1] ? weight / n_on : 0.0;
    }
  };
  run(20);  // first solves may size the solver's workspace
  allocations = 0;
  solved = 0;
  run(100);
  ctl.setCommand(trajectory::PlannerCommand::goal(0.5, 0.0), m.time_s);  // replanning may allocate: not per cycle
  run(300);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(solved, 400);
  EXPECT_TRUE(ctl.telemetry().walking);
}


// The torque layer's cycle (dynamics, the torque QP, the torque command) allocates nothing either; the
// robot again follows perfectly: the measured joints are the command's position (where the QP's
// accelerations take them in one period).
TEST(WalkingControllerAlloc, TorqueModeStepDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  auto options = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  options.whole_body_mode = WholeBodyMode::Torque;
  WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  ASSERT_NE(ctl.torqueQp(), nullptr);
  ASSERT_EQ(ctl.velocityQp(), nullptr);
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  const double weight = robot.model.totalMass() * 9.81;
  m.left_foot_wrench << 0, 0, weight / 2, 0, 0, 0;
  m.right_foot_wrench = m.left_foot_wrench;
  ctl.reset(m);
  JointCommand command;
  command.resize(robot.model.nJoints());
  const double dt = options.layers.trajectory.control_period_s;
  std::size_t allocations = 0;
  int solved = 0;
  auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) {
      testing::AllocationCounter counter;
      solved += ctl.step(m, command) ? 1 : 0;
      allocations += counter.count();
      ASSERT_TRUE(command.is_torque);
      m.time_s += dt;
      m.joint_velocities = command.torque.velocity;
      m.joint_positions = command.torque.position;
      const bool* on = ctl.telemetry().feet_contact;
      const int n_on = (on[0] ? 1 : 0) + (on[1] ? 1 : 0);
      m.left_foot_wrench[2] = on[0] ? weight / n_on : 0.0;
      m.right_foot_wrench[2] = on[1] ? weight / n_on : 0.0;
    }
  };
  run(20);
  allocations = 0;
  solved = 0;
  run(100);
  ctl.setCommand(trajectory::PlannerCommand::goal(0.5, 0.0), m.time_s);
  run(200);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(solved, 300);
  EXPECT_TRUE(ctl.telemetry().walking);
  EXPECT_TRUE(command.torque.isValid(robot.model.nJoints()));
}

}  // namespace
}  // namespace telewalk::control
