#include "trajectory/walking_trajectory.hpp"

#include "io/config.hpp"
#include "plan_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace telewalk::trajectory {
namespace {

WalkingTrajectory::Options shippedOptions() {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  return WalkingTrajectory::Options::fromConfig(file.root());
}

void expectSameState(const DcmState& a, const DcmState& b, double tol) {
  EXPECT_LT((a.dcm - b.dcm).norm(), tol);
  EXPECT_LT((a.dcm_velocity - b.dcm_velocity).norm(), tol);
  EXPECT_LT((a.zmp - b.zmp).norm(), tol);
  EXPECT_LT((a.com - b.com).norm(), tol);
  EXPECT_LT((a.com_velocity - b.com_velocity).norm(), tol);
}

TEST(WalkingTrajectory, ReplanningAtAMergePointIsContinuous) {
  for (auto interp : {DcmTrajectory::Interpolation::Cubic, DcmTrajectory::Interpolation::Quintic}) {
    auto o = shippedOptions();
    o.dcm.ds_interpolation = interp;
    WalkingTrajectory walk(o);
    walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
    EXPECT_NEAR(walk.setCommand(PlannerCommand::goal(1.0, 0.0), 0.0), o.control_period_s, 1e-12) << "standing: now";
    for (double t = 0.0; t < 2.3; t += o.control_period_s) walk.advance(t);
    const double t_merge = walk.setCommand(PlannerCommand::goal(0.6, 0.4), 2.3);
    ASSERT_GT(t_merge, 2.3);
    const ContactState c = walk.contactAt(t_merge);
    EXPECT_TRUE(c.left_in_contact && c.right_in_contact) << "merge points are in double support";
    const DcmTrajectory& old_dcm = walk.dcmTrajectoryAt(t_merge - 1e-9);
    const DcmTrajectory& new_dcm = walk.dcmTrajectoryAt(t_merge);
    ASSERT_NE(&old_dcm, &new_dcm);
    const DcmState a = old_dcm.evaluate(t_merge), b = new_dcm.evaluate(t_merge);
    expectSameState(a, b, 1e-9);
    if (interp == DcmTrajectory::Interpolation::Quintic) {
      EXPECT_LT((a.dcm_acceleration - b.dcm_acceleration).norm(), 1e-9);
      EXPECT_LT((a.zmp_velocity - b.zmp_velocity).norm(), 1e-9);
    }
    // Feet where they were.
    const ContactState before = walk.footstepsAt(t_merge - 1e-9).contactAt(t_merge);
    EXPECT_NEAR(before.left.x, c.left.x, 1e-12);
    EXPECT_NEAR(before.right.y, c.right.y, 1e-12);
    walk.advance(t_merge);
    EXPECT_FALSE(walk.hasPendingPlan());
    testing::expectPlanRespectsLimits(walk.footstepsAt(t_merge), o.planner);
  }
}

/// Sample-to-sample changes bounded by a speed times the period: no jump at any period.
void runSampled(double period) {
  auto o = shippedOptions();
  o.control_period_s = period;
  WalkingTrajectory walk(o);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  WalkingReference prev, ref;
  walk.evaluate(0.0, prev);
  int replans = 0;
  const PlannerCommand commands[] = {PlannerCommand::goal(0.8, 0.0), PlannerCommand::goal(0.6, 0.3),
                                     PlannerCommand::velocity(0.0, 0.3, 2.0), PlannerCommand::goal(0.5, -0.2),
                                     PlannerCommand::stop()};
  const int steps = static_cast<int>(std::lround(14.0 / period));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * period;
    if (k % static_cast<int>(std::lround(2.0 / period)) == 0 && replans < 5) walk.setCommand(commands[replans++], t);
    walk.advance(t);
    walk.evaluate(t, ref);
    const double bound = 1.0 * period + 1e-9;  // 1 m/s: far above any planned speed
    ASSERT_LT((ref.dcm.dcm - prev.dcm.dcm).norm(), bound) << "t = " << t;
    ASSERT_LT((ref.dcm.com - prev.dcm.com).norm(), bound) << "t = " << t;
    ASSERT_LT((ref.dcm.com_velocity - prev.dcm.com_velocity).norm(), 5.0 * period) << "t = " << t;
    for (const auto* f : {&ref.left, &ref.right}) {
      const auto* g = f == &ref.left ? &prev.left : &prev.right;
      ASSERT_LT((f->pose.position() - g->pose.position()).norm(), bound) << "t = " << t;
      if (f->in_contact && g->in_contact) { ASSERT_LT((f->pose.position() - g->pose.position()).norm(), 1e-12); }
    }
    prev = ref;
  }
  EXPECT_EQ(replans, 5);
  EXPECT_TRUE(walk.isStanding(steps * period));
  const FootstepPlan& last = walk.footstepsAt(steps * period);
  testing::expectPlanRespectsLimits(last, o.planner);
}

TEST(WalkingTrajectory, SampledAt10msIsContinuous) { runSampled(0.01); }
TEST(WalkingTrajectory, SampledAt2msIsContinuous) { runSampled(0.002); }
TEST(WalkingTrajectory, SampledAt1msIsContinuous) { runSampled(0.001); }

TEST(WalkingTrajectory, ShippedConfigLoads) {
  const auto o = shippedOptions();
  EXPECT_DOUBLE_EQ(o.control_period_s, 0.01);
  EXPECT_DOUBLE_EQ(o.planner.nominal_width, 0.16);
  EXPECT_DOUBLE_EQ(o.feet.zmp_box.left.x_max, 0.05);
  EXPECT_NEAR(o.dcm.omega(), std::sqrt(9.81 / 0.53), 1e-12);
}

}  // namespace
}  // namespace telewalk::trajectory
