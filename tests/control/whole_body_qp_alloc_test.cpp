// A whole-body QP cycle (build + active-set solve) allocates nothing once warmed up.
#include <gtest/gtest.h>

#include "support/alloc_counter.hpp"
#include "whole_body_qp_fixture.hpp"

namespace telewalk::control {
namespace {

TEST(WholeBodyQpAlloc, CycleDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  Fixture f;
  WholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  f.ref.com_position.x() += 0.01;
  ASSERT_TRUE(f.run(qp, 5));  // first solves at this size may allocate
  testing::AllocationCounter counter;
  ASSERT_TRUE(f.run(qp, 50));
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace telewalk::control
