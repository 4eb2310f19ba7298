#pragma once
// Shared checks of footstep plans against the planner limits.
#include "trajectory/unicycle_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace telewalk::trajectory::testing {

/// Every step of `plan` respects the limits of `o`; the plan ends with the feet parallel at the
/// nominal width. `first_duration_free`: the first step follows a partial double support.
inline void expectPlanRespectsLimits(const FootstepPlan& plan, const UnicyclePlanner::Options& o) {
  constexpr double eps = 1e-9;
  const double deg = std::numbers::pi / 180.0;
  const int n = static_cast<int>(plan.steps.size());
  for (int i = 0; i < n; ++i) {
    const Footstep& s = plan.steps[i];
    SCOPED_TRACE("step " + std::to_string(i));
    if (i > 0) {
      EXPECT_NE(s.foot, plan.steps[i - 1].foot) << "steps alternate";
    }
    const PlanarPose stance = plan.poseAfter(otherFoot(s.foot), i);
    const Eigen::Vector2d rel = stance.inverseTransform(s.pose.position());
    EXPECT_LE(rel.norm(), o.max_step_length + eps);
    EXPECT_GE(lateralSign(s.foot) * rel.y(), o.min_width - eps);
    EXPECT_LE(std::abs(wrapAngle(s.pose.yaw - stance.yaw)), o.max_angle_variation_deg * deg + eps);
    const PlanarPose before = plan.poseAfter(s.foot, i);
    const bool last = i == n - 1;
    if (!last) {
      EXPECT_TRUE((s.pose.position() - before.position()).norm() >= o.min_step_length - eps ||
                  std::abs(wrapAngle(s.pose.yaw - before.yaw)) >= o.min_angle_variation_deg * deg - eps);
    }
    const double ss = s.t_touchdown_s - s.t_lift_s;
    EXPECT_GT(ss, 0.0);
    if (i > 0) {
      const double T = s.t_touchdown_s - plan.steps[i - 1].t_touchdown_s;
      EXPECT_GE(T, o.min_step_duration_s - eps);
      EXPECT_LE(T, o.max_step_duration_s + eps);
      EXPECT_NEAR((T - ss) / ss, o.switch_over_swing_ratio, 1e-9);
    } else {
      EXPECT_GE(ss, o.singleSupport(o.min_step_duration_s) - eps);
      EXPECT_LE(ss, o.singleSupport(o.max_step_duration_s) + eps);
      EXPECT_GT(s.t_lift_s, plan.t_start_s);
    }
  }
  // Feet parallel at the nominal width at the end.
  const PlanarPose l = plan.poseAfter(Foot::Left, n), r = plan.poseAfter(Foot::Right, n);
  EXPECT_NEAR(wrapAngle(l.yaw - r.yaw), 0.0, 1.5e-3);
  const Eigen::Vector2d rel = r.inverseTransform(l.position());
  EXPECT_NEAR(rel.x(), 0.0, 1.5e-3);
  EXPECT_NEAR(rel.y(), o.nominal_width, 1.5e-3);
  EXPECT_GT(plan.t_end_s, n > 0 ? plan.steps.back().t_touchdown_s : plan.t_start_s);
}

inline PlannerStart standingStart(const UnicyclePlanner::Options& o, Foot first = Foot::Left) {
  PlannerStart s;
  s.left = {0.0, 0.5 * o.nominal_width, 0.0};
  s.right = {0.0, -0.5 * o.nominal_width, 0.0};
  s.first_swing = first;
  return s;
}

}  // namespace telewalk::trajectory::testing
