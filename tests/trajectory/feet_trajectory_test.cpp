#include "trajectory/feet_trajectory.hpp"

#include "plan_checks.hpp"

#include <gtest/gtest.h>

namespace telewalk::trajectory {
namespace {

TEST(FeetTrajectory, SwingsAreSmoothWithTheApexHeightAndRestAtContact) {
  UnicyclePlanner::Options po;
  UnicyclePlanner planner(po);
  FootstepPlan plan;
  planner.plan(testing::standingStart(po), PlannerCommand::velocity(0.12, 0.1), plan);
  ASSERT_GE(plan.steps.size(), 3u);
  FeetTrajectory::Options fo;
  FeetTrajectory feet(fo);
  feet.setPlan(&plan);
  const double h = 1e-6;
  for (const Footstep& s : plan.steps) {
    // Zero velocity at lift-off and touch-down, at the start / landing pose.
    for (double t : {s.t_lift_s, s.t_touchdown_s}) {
      const FootState f = feet.evaluate(s.foot, t);
      EXPECT_LT(f.v_W.norm(), 1e-12);
      EXPECT_NEAR(f.yaw_rate, 0.0, 1e-12);
      EXPECT_NEAR(f.z, 0.0, 1e-12);
    }
    const FootState landed = feet.evaluate(s.foot, s.t_touchdown_s);
    EXPECT_NEAR(landed.pose.x, s.pose.x, 1e-12);
    EXPECT_NEAR(landed.pose.y, s.pose.y, 1e-12);
    EXPECT_TRUE(landed.in_contact);
    const double apex_t = s.t_lift_s + fo.swing_apex_ratio * (s.t_touchdown_s - s.t_lift_s);
    const FootState apex = feet.evaluate(s.foot, apex_t);
    EXPECT_NEAR(apex.z, fo.swing_height, 1e-12);
    EXPECT_NEAR(apex.v_W.z(), 0.0, 1e-9);
    EXPECT_FALSE(apex.in_contact);
    EXPECT_TRUE(feet.evaluate(otherFoot(s.foot), apex_t).in_contact);
    // Velocities are the derivatives of the poses.
    for (double t = s.t_lift_s + 0.01; t < s.t_touchdown_s - 0.01; t += 0.02) {
      const FootState a = feet.evaluate(s.foot, t + h), b = feet.evaluate(s.foot, t - h), m = feet.evaluate(s.foot, t);
      EXPECT_NEAR((a.pose.x - b.pose.x) / (2 * h), m.v_W.x(), 1e-6);
      EXPECT_NEAR((a.pose.y - b.pose.y) / (2 * h), m.v_W.y(), 1e-6);
      EXPECT_NEAR((a.z - b.z) / (2 * h), m.v_W.z(), 1e-6);
      EXPECT_NEAR(wrapAngle(a.pose.yaw - b.pose.yaw) / (2 * h), m.yaw_rate, 1e-6);
      EXPECT_GE(m.z, 0.0);
      EXPECT_LE(m.z, fo.swing_height + 1e-12);
    }
  }
}

}  // namespace
}  // namespace telewalk::trajectory
