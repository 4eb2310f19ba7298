// The whole-body QP: hard tasks are met to solver accuracy, soft tasks converge when integrated,
// joint limits hold, infeasibility is reported (never a garbage "solved"), and a cycle allocates nothing.
#include <gtest/gtest.h>

#include "control/whole_body_qp.hpp"
#include "model/stance.hpp"
#include "solvers/registry.hpp"
#include "whole_body_qp_fixture.hpp"

namespace telewalk::control {
namespace {

TEST(WholeBodyQp, AtRestTheSolutionIsZero) {
  Fixture f;
  WholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  model::forwardKinematics(f.robot.model, f.data, f.X_WB, f.s);
  const auto& r = qp.solve(f.data, f.s, f.ref, 0.01);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  EXPECT_LT(qp.velocity().cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(qp.velocity().size(), 32);
  EXPECT_LT(r.residuals.primal, 1e-9);
  // The base is eliminated with the left-foot rows: the QP is over the 26 joint velocities.
  EXPECT_EQ(qp.problem().numConstraints(), 9);
  EXPECT_EQ(qp.problem().numVariables(), 26);
}

// The QP over s_dot (base eliminated) and the QP over nu give the same nu, to 1e-8, along a motion
// that moves the CoM, drives a hand into the joint limits (active bounds) and walks a foot.
TEST(WholeBodyQp, EliminatedBaseGivesTheSameVelocitiesAsTheFullQp) {
  Fixture f;
  WholeBodyQpParams full_params;
  full_params.eliminate_base = false;
  WholeBodyQp reduced(f.robot, {}, qp::makeSolver("active-set"));
  WholeBodyQp full(f.robot, full_params, qp::makeSolver("active-set"));
  EXPECT_EQ(full.problem().numVariables(), 32);
  EXPECT_EQ(full.problem().numConstraints(), 15);
  f.ref.com_position += Eigen::Vector3d(0.03, -0.02, -0.01);
  f.ref.right_hand.translation() += Eigen::Vector3d(0.0, -1.0, 0.3);  // unreachable: arm into its limits
  f.ref.left_foot_velocity << 0.05, 0.0, 0.02, 0.0, 0.1, 0.0;         // a moving left foot
  f.ref.walking = true;
  int with_active_bounds = 0;
  for (int k = 0; k < 150; ++k) {
    SCOPED_TRACE(k);
    model::forwardKinematics(f.robot.model, f.data, f.X_WB, f.s);
    const auto& rr = reduced.solve(f.data, f.s, f.ref, 0.01);
    const auto& rf = full.solve(f.data, f.s, f.ref, 0.01);
    ASSERT_TRUE(rr.isSolutionUsable()) << rr.message;
    ASSERT_TRUE(rf.isSolutionUsable()) << rf.message;
    const double scale = std::max(1.0, full.velocity().cwiseAbs().maxCoeff());
    ASSERT_LT((reduced.velocity() - full.velocity()).cwiseAbs().maxCoeff(), 1e-8 * scale);
    if (rr.summary.active_constraints > reduced.numEqualities()) ++with_active_bounds;
    model::integrateConfiguration(f.X_WB, f.s, full.velocity(), 0.01);
  }
  EXPECT_GT(with_active_bounds, 20);  // the comparison covered solves with active joint bounds
}

TEST(WholeBodyQp, CoMMovesFeetStayHandsFollow) {
  Fixture f;
  // The wrists are locked, so a hand translation with a fixed orientation is not reachable: weigh the
  // hand orientation lightly here to test position tracking.
  WholeBodyQpParams p;
  p.hand_weight_standing.tail<3>().setConstant(0.01);
  // The arms' postural task pulls back towards the home posture (the paper's "large hand error");
  // soften it so the hand can show that it tracks.
  for (auto& g : f.robot.groups)
    if (g.role == model::JointRole::Arm) {
      g.posture_weight = 0.02;
      g.posture_gain = 1.0;
    }
  WholeBodyQp qp(f.robot, p, qp::makeSolver("active-set"));
  const Eigen::Isometry3d L0 = f.ref.left_foot, R0 = f.ref.right_foot;
  f.ref.com_position += Eigen::Vector3d(0.02, 0.03, -0.01);
  f.ref.left_hand.translation() += Eigen::Vector3d(0.05, 0.0, 0.05);
  const Eigen::Vector3d hand0 = model::framePose(f.robot.model, f.data, f.robot.frames.left_hand).translation();
  ASSERT_TRUE(f.run(qp, 600));
  EXPECT_LT((model::centerOfMass(f.data) - f.ref.com_position).norm(), 1e-4);
  const auto& m = f.robot.model;
  EXPECT_LT((model::framePose(m, f.data, f.robot.frames.left_sole).matrix() - L0.matrix()).norm(), 1e-6);
  EXPECT_LT((model::framePose(m, f.data, f.robot.frames.right_sole).matrix() - R0.matrix()).norm(), 1e-6);
  // The hand is a soft task competing with the posture: it gets most of the way, not all.
  const double e0 = (hand0 - f.ref.left_hand.translation()).norm();
  const double e1 = (model::framePose(m, f.data, f.robot.frames.left_hand).translation() - f.ref.left_hand.translation()).norm();
  EXPECT_LT(e1, 0.3 * e0);
  // Joint limits hold throughout.
  EXPECT_TRUE((f.s.array() >= m.lowerLimits().array()).all());
  EXPECT_TRUE((f.s.array() <= m.upperLimits().array()).all());
}

TEST(WholeBodyQp, JointLimitsHoldAgainstAnUnreachableTarget) {
  Fixture f;
  WholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  // A hand target 1 m away drives the arm into its limits; the integrated joints never leave them.
  f.ref.right_hand.translation() += Eigen::Vector3d(0.0, -1.0, 0.3);
  const auto& m = f.robot.model;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(f.run(qp, 1));
    ASSERT_TRUE((f.s.array() >= m.lowerLimits().array() - 1e-9).all());
    ASSERT_TRUE((f.s.array() <= m.upperLimits().array() + 1e-9).all());
  }
}

// Both sides of the range: targets in six directions drive the arms into upper and lower limits (the
// test checks it reached both, so that a QP without its upper-limit rows fails here: issue 29's
// mutation check found the test above exercised lower limits only).
TEST(WholeBodyQp, UpperAndLowerJointLimitsBothHold) {
  const Eigen::Vector3d pushes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  bool reached_upper = false, reached_lower = false;
  for (const Eigen::Vector3d& d : pushes) {
    Fixture f;
    WholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
    f.ref.left_hand.translation() += 0.8 * d;
    f.ref.right_hand.translation() += 0.8 * d;
    const auto& m = f.robot.model;
    for (int k = 0; k < 300; ++k) {
      ASSERT_TRUE(f.run(qp, 1));
      ASSERT_TRUE((f.s.array() <= m.upperLimits().array() + 1e-9).all()) << "direction " << d.transpose();
      ASSERT_TRUE((f.s.array() >= m.lowerLimits().array() - 1e-9).all()) << "direction " << d.transpose();
      reached_upper = reached_upper || ((m.upperLimits() - f.s).array() < 0.02).any();
      reached_lower = reached_lower || ((f.s - m.lowerLimits()).array() < 0.02).any();
    }
  }
  EXPECT_TRUE(reached_upper) << "no joint came within 0.02 rad of its upper limit: the test does not exercise it";
  EXPECT_TRUE(reached_lower);
}

TEST(WholeBodyQp, InfeasibleIsReportedNotSolved) {
  Fixture f;
  WholeBodyQpParams p;
  p.velocity_limit_scale = 0.01;  // joints nearly frozen
  p.com_kp = 50;
  WholeBodyQp qp(f.robot, p, qp::makeSolver("active-set"));
  f.ref.com_position += Eigen::Vector3d(0.1, 0, 0);  // needs 5 m/s of CoM velocity now
  model::forwardKinematics(f.robot.model, f.data, f.X_WB, f.s);
  const auto& r = qp.solve(f.data, f.s, f.ref, 0.01);
  EXPECT_FALSE(r.isSolutionUsable());
  EXPECT_EQ(r.status, qp::QpStatus::Infeasible) << r.message;
}

TEST(WholeBodyQp, OrientationErrorIsTheVeeOfTheSkewPart) {
  const Eigen::Matrix3d Rs = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d small(1e-4, -2e-4, 3e-4);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(small.norm(), small.normalized()).toRotationMatrix() * Rs;
  EXPECT_LT((orientationError(R, Rs) - small).norm(), 1e-10);
  EXPECT_LT(orientationError(Rs, Rs).norm(), 1e-15);
}

}  // namespace
}  // namespace telewalk::control
