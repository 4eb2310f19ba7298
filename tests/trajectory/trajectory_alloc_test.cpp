// The per-cycle queries of the trajectory layer allocate nothing; replanning allocates nothing
// either once the buffers are reserved at construction (bounded by UnicyclePlanner::maxSteps()).
#include "trajectory/walking_trajectory.hpp"

#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

namespace telewalk::trajectory {
namespace {

TEST(TrajectoryAlloc, CycleAndReplanAllocateNothing) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  WalkingTrajectory::Options o;
  WalkingTrajectory walk(o);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  WalkingReference ref;
  SupportPolygon poly;
  std::size_t cycle_allocs = 0, replan_allocs = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * o.control_period_s;
    if (k % 100 == 0) {
      telewalk::testing::AllocationCounter counter;
      walk.setCommand(k % 200 == 0 ? PlannerCommand::goal(1.0, 0.2) : PlannerCommand::velocity(0.1, -0.2), t);
      replan_allocs += counter.count();
    }
    telewalk::testing::AllocationCounter counter;
    walk.advance(t);
    walk.evaluate(t, ref);
    walk.supportPolygonAt(t + 0.3, o.feet.zmp_box, poly);
    cycle_allocs += counter.count();
  }
  EXPECT_EQ(cycle_allocs, 0u);
  EXPECT_EQ(replan_allocs, 0u);
}

}  // namespace
}  // namespace telewalk::trajectory
