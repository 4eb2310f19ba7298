// The walking controller's safety reactions: a QP that is not solved, or a measurement holding NaN,
// never changes the joint references; the failure is counted and reported.
#include <gtest/gtest.h>

#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "model/stance.hpp"
#include "solvers/registry.hpp"

namespace telewalk::control {
namespace {

struct Standing {
  model::RobotDescription robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  io::ConfigFile cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  WalkingControllerOptions options = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  io::RobotMeasurement m;
  Standing() {
    m.joint_positions = robot.home_posture;
    m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
    m.left_foot_wrench << 0, 0, robot.model.totalMass() * 9.81 / 2, 0, 0, 0;
    m.right_foot_wrench = m.left_foot_wrench;
  }
};

TEST(WalkingController, InfeasibleQpHoldsTheLastSafeReference) {
  Standing s;
  s.options.whole_body.velocity_limit_scale = 0.01;  // joints nearly frozen
  WalkingController ctl(s.robot, s.options, qp::makeSolver("active-set"));
  ctl.reset(s.m);
  Eigen::VectorXd q(s.robot.model.nJoints());
  const Eigen::VectorXd q_safe = s.m.joint_positions;  // the references at reset
  // The robot is measured leaning far forward: the DCM controller asks for a CoM velocity the
  // frozen joints cannot give, so the CoM equality is infeasible.
  s.m.joint_positions[s.robot.model.jointIndex("l_ankle_pitch")] += 0.3;
  s.m.joint_positions[s.robot.model.jointIndex("r_ankle_pitch")] += 0.3;
  s.m.time_s += 0.01;
  EXPECT_FALSE(ctl.step(s.m, q));
  EXPECT_EQ(q, q_safe);
  EXPECT_TRUE(ctl.telemetry().held_reference);
  EXPECT_NE(ctl.telemetry().qp_status, qp::QpStatus::Solved);
  EXPECT_EQ(ctl.failures(), 1);
}

TEST(WalkingController, NanMeasurementIsRejected) {
  Standing s;
  WalkingController ctl(s.robot, s.options, qp::makeSolver("active-set"));
  ctl.reset(s.m);
  Eigen::VectorXd q(s.robot.model.nJoints());
  ASSERT_TRUE(ctl.step(s.m, q));
  const Eigen::VectorXd q_safe = q;
  for (int which = 0; which < 4; ++which) {
    io::RobotMeasurement bad = s.m;
    bad.time_s += 0.01 * (which + 1);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (which == 0) bad.joint_positions[5] = nan;
    if (which == 1) bad.joint_velocities[0] = std::numeric_limits<double>::infinity();
    if (which == 2) bad.left_foot_wrench[2] = nan;
    if (which == 3) bad.time_s = nan;
    EXPECT_FALSE(ctl.step(bad, q)) << which;
    EXPECT_EQ(q, q_safe) << which;
    EXPECT_TRUE(q.allFinite());
  }
  EXPECT_EQ(ctl.rejectedMeasurements(), 4);
  // A good measurement afterwards is accepted again.
  s.m.time_s += 0.05;
  EXPECT_TRUE(ctl.step(s.m, q));
}

// Issue 14: with an IMU in the measurement, a broken IMU sample (NaN) is not a reason to hold the
// references (the base estimator falls back to the leg kinematics), while NaN in the joints or the
// wrenches is still rejected; a saturated force sensor (clipped, finite) is acted on as measured.
TEST(WalkingController, ImuNanFallsBackSensorNanIsRejected) {
  Standing s;
  WalkingController ctl(s.robot, s.options, qp::makeSolver("active-set"));
  model::RobotData d(s.robot.model);
  const Eigen::Isometry3d X_WB = model::basePoseFromFrame(s.robot.model, d, s.robot.home_posture, s.robot.frames.left_sole,
                                                          Eigen::Isometry3d::Identity());
  s.m.imu.valid = true;
  s.m.imu.orientation_WB = Eigen::Quaterniond(X_WB.linear());
  ctl.reset(s.m);
  Eigen::VectorXd q(s.robot.model.nJoints());
  ASSERT_TRUE(ctl.step(s.m, q));
  io::RobotMeasurement bad = s.m;
  bad.time_s += 0.01;
  bad.imu.angular_velocity_B.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ctl.step(bad, q));
  EXPECT_TRUE(q.allFinite());
  EXPECT_TRUE(ctl.telemetry().base_estimated.matrix().allFinite());
  EXPECT_LT((ctl.telemetry().base_estimated.translation() - X_WB.translation()).norm(), 1e-6);
  bad.time_s += 0.01;
  bad.joint_positions[2] = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd q_safe = q;
  EXPECT_FALSE(ctl.step(bad, q));
  EXPECT_EQ(q, q_safe);
  EXPECT_EQ(ctl.rejectedMeasurements(), 1);
  io::RobotMeasurement saturated = s.m;
  saturated.time_s = bad.time_s + 0.01;
  saturated.left_foot_wrench << 0, 0, 1500.0, 50.0, -50.0, 0;  // every axis at a 1500 N / 50 N m range
  EXPECT_TRUE(ctl.step(saturated, q));
  EXPECT_TRUE(q.allFinite());
}

}  // namespace
}  // namespace telewalk::control
