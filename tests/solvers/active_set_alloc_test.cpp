// No heap allocation inside ActiveSetSolver::solve() after the first solve at a size.
#include "solvers/active_set_solver.hpp"
#include "support/alloc_counter.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

namespace telewalk::qp {
namespace {

TEST(ActiveSetAllocation, SolveDoesNotAllocateAfterTheFirstSolve) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  for (const bool drift_hessian : {true, false}) {
    std::mt19937 rng(5);
    testing::WholeBodySequence seq(rng, 35, 15, drift_hessian);
    seq.drift = 0.05;
    ActiveSetSolver solver;
    solver.reserve(35, 15);
    ASSERT_EQ(solver.solve(seq.problem).status, QpStatus::Solved);
    std::size_t total = 0;
    int solved = 0;
    for (int k = 1; k < 300; ++k) {
      seq.step(k);  // allocates (outside the counted region)
      if (k % 100 == 0) solver.resetWarmStart();
      std::size_t count = 0;
      {
        telewalk::testing::AllocationCounter counter;
        const QpResult& r = solver.solve(seq.problem);
        count = counter.count();
        solved += r.status == QpStatus::Solved ? 1 : 0;
      }
      total += count;
      EXPECT_EQ(count, 0u) << "cycle " << k << (drift_hessian ? " (drifting H)" : " (fixed H)");
    }
    EXPECT_EQ(solved, 299);
    EXPECT_EQ(total, 0u);
  }
}

TEST(ActiveSetAllocation, ProximalPathDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  std::mt19937 rng(8);
  testing::KnownQpSpec spec;
  spec.n = 12;
  spec.psd_rank = 6;
  spec.m_eq = 2;
  spec.m_ineq = 8;
  spec.bounded_fraction = 1.0;
  auto k = testing::makeKnownQp(rng, spec);
  ActiveSetSolver solver;
  ASSERT_EQ(solver.solve(k.problem).status, QpStatus::Solved);
  k.problem.g *= 1.01;
  telewalk::testing::AllocationCounter counter;
  solver.solve(k.problem);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace telewalk::qp
