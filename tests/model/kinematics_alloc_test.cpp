// The kinematics and dynamics update of one control cycle allocates nothing after RobotData's and
// DynamicsData's construction.
#include <gtest/gtest.h>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::model {
namespace {

TEST(KinematicsAlloc, FullUpdateDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const RobotDescription robot = RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const RobotModel& m = robot.model;
  RobotData d(m);
  DynamicsData dyn(m);
  Eigen::MatrixXd J(6, m.nv()), Jc(3, m.nv()), M(m.nv(), m.nv());
  Eigen::VectorXd h(m.nv());
  Eigen::VectorXd s = robot.home_posture, nu = Eigen::VectorXd::Constant(m.nv(), 0.1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double sink = 0;
  {
    // The counter must see allocations at all, or a zero below would prove nothing.
    testing::AllocationCounter probe;
    Eigen::VectorXd tmp(100);
    sink += tmp.size();
#ifndef TELEWALK_ALLOC_COUNTER_DISABLED
    ASSERT_GT(probe.count(), 0u);
#endif
  }
  testing::AllocationCounter counter;
  for (int k = 0; k < 10; ++k) {
    s[0] += 0.01;
    forwardKinematics(m, d, X, s);
    for (int f : {robot.frames.left_sole, robot.frames.right_sole, robot.frames.left_hand, robot.frames.torso}) {
      frameJacobian(m, d, f, J);
      sink += framePose(m, d, f).translation().x() + J(0, 7);
    }
    comJacobian(m, d, Jc);
    forwardVelocities(m, d, nu);
    sink += frameBiasAcceleration(m, d, robot.frames.left_sole)[0] + comBiasAcceleration(m, d)[0];
    massMatrix(m, d, dyn, M);
    biasForces(m, d, dyn, nu, kStandardGravity, h);
    inverseDynamics(m, d, dyn, nu, nu, kStandardGravity, h);
    sink += M(7, 7) + h[8];
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace telewalk::model
