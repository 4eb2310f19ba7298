#include "trajectory/unicycle_planner.hpp"

#include "plan_checks.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace telewalk::trajectory {
namespace {

using testing::expectPlanRespectsLimits;
using testing::standingStart;

class PlannerTest : public ::testing::Test {
 protected:
  UnicyclePlanner::Options options;
  FootstepPlan plan;
};

TEST_F(PlannerTest, StraightGoalWalksForwardWithinLimits) {
  UnicyclePlanner planner(options);
  planner.plan(standingStart(options), PlannerCommand::goal(0.5, 0.0), plan);
  ASSERT_GE(plan.steps.size(), 4u);
  expectPlanRespectsLimits(plan, options);
  // Reaches the goal: the unicycle's tracked point (0.1 ahead of the mid-feet) ends at x = 0.5.
  const PlanarPose mid = midFeetFrame(plan.poseAfter(Foot::Left, 100), plan.poseAfter(Foot::Right, 100));
  EXPECT_NEAR(mid.x + options.reference_point.x(), 0.5, 0.03);
  EXPECT_NEAR(mid.y, 0.0, 0.01);
  EXPECT_NEAR(mid.yaw, 0.0, 1e-6);
  // Straight walking at the maximum speed uses nominal steps.
  EXPECT_NEAR(plan.steps[2].t_touchdown_s - plan.steps[1].t_touchdown_s, options.nominal_step_duration_s, 1e-9);
}

TEST_F(PlannerTest, CurvedVelocityCommandTurnsWithinLimits) {
  UnicyclePlanner planner(options);
  planner.plan(standingStart(options), PlannerCommand::velocity(0.1, 0.15), plan);
  ASSERT_GE(plan.steps.size(), 5u);
  expectPlanRespectsLimits(plan, options);
  const PlanarPose mid = midFeetFrame(plan.poseAfter(Foot::Left, 100), plan.poseAfter(Foot::Right, 100));
  EXPECT_GT(mid.yaw, 0.3);
  EXPECT_GT(mid.y, 0.05);
}

TEST_F(PlannerTest, LateralGoalTurnsTowardsItWithinLimits) {
  UnicyclePlanner planner(options);
  PlannerStart start = standingStart(options);
  start.choose_first_swing = true;
  planner.plan(start, PlannerCommand::goal(0.0, 0.6), plan);
  ASSERT_GE(plan.steps.size(), 4u);
  EXPECT_EQ(plan.steps.front().foot, Foot::Left) << "a goal on the left starts with the left foot";
  expectPlanRespectsLimits(plan, options);
  const PlanarPose mid = midFeetFrame(plan.poseAfter(Foot::Left, 100), plan.poseAfter(Foot::Right, 100));
  // The yaw-rate limit (15 deg / 0.75 s * 0.7) makes the turn slow: within the 5 s horizon the
  // robot turns towards the goal and gets closer, it does not reach it.
  const Eigen::Vector2d tracked = mid.transform(options.reference_point);
  EXPECT_LT((tracked - Eigen::Vector2d(0.0, 0.6)).norm(), 0.8 * (Eigen::Vector2d(0.1, 0.0) - Eigen::Vector2d(0.0, 0.6)).norm());
  EXPECT_GT(mid.yaw, 0.5);
}

TEST_F(PlannerTest, GoalBehindAndRightWithinLimits) {
  UnicyclePlanner planner(options);
  PlannerStart start = standingStart(options);
  start.choose_first_swing = true;
  planner.plan(start, PlannerCommand::goal(-0.3, -0.4), plan);
  EXPECT_EQ(plan.steps.front().foot, Foot::Right);
  expectPlanRespectsLimits(plan, options);
}

TEST_F(PlannerTest, TurnInPlaceKeepsTheMidpointAndRotates) {
  UnicyclePlanner planner(options);
  planner.plan(standingStart(options), PlannerCommand::velocity(0.0, 0.3, 3.0), plan);
  ASSERT_GE(plan.steps.size(), 4u);
  expectPlanRespectsLimits(plan, options);
  const int n = static_cast<int>(plan.steps.size());
  const PlanarPose mid = midFeetFrame(plan.poseAfter(Foot::Left, n), plan.poseAfter(Foot::Right, n));
  const double w_max = options.maxYawRate();
  EXPECT_NEAR(mid.yaw, std::min(0.3, w_max) * 3.0, 0.05);
  // In place: the mid-feet point stays within a few centimetres of the start.
  EXPECT_LT(mid.position().norm(), 0.03);
  for (const Footstep& s : plan.steps) EXPECT_LT(s.pose.position().norm(), 0.5 * options.nominal_width + 0.03);
}

TEST_F(PlannerTest, StopSquaresTheFeetWithOneStep) {
  UnicyclePlanner planner(options);
  PlannerStart start = standingStart(options, Foot::Right);
  start.left = {0.12, 0.08, 0.1};  // left foot ahead and turned: the stop squares the right one
  planner.plan(start, PlannerCommand::stop(), plan);
  ASSERT_EQ(plan.steps.size(), 1u);
  EXPECT_EQ(plan.steps[0].foot, Foot::Right);
  expectPlanRespectsLimits(plan, options);
}

TEST_F(PlannerTest, StopFromParallelFeetTakesNoStep) {
  UnicyclePlanner planner(options);
  planner.plan(standingStart(options), PlannerCommand::stop(), plan);
  EXPECT_TRUE(plan.steps.empty());
  EXPECT_GT(plan.t_end_s, plan.t_start_s);
}

TEST_F(PlannerTest, OptionsRejectInconsistentLimits) {
  options.min_width = 0.2;
  options.nominal_width = 0.16;
  EXPECT_NE(options.check().find("nominal_width"), std::string::npos);
}

}  // namespace
}  // namespace telewalk::trajectory
