// No heap allocation inside SqpSolver::solve() after the first solve at a size: full solves and
// real-time iterations, exact Hessian and Gauss-Newton, warm-started from the shifted solution.
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

namespace telewalk::nlp {
namespace {

void expectNoAllocation(bool exact_hessian, int real_time_iterations) {
  UnicycleMpcParameters p;
  p.exact_hessian = exact_hessian;
  UnicycleMpcProblem problem(p);
  // Gauss-Newton converges linearly: it stops at 1e-6 (the default 1e-9 is for Newton steps).
  const double tolerance = exact_hessian ? 1e-9 : 1e-6;
  auto solver = makeNlpSolver("sqp", {{"real_time_iterations", std::int64_t{real_time_iterations}},
                                      {"tolerance", tolerance},
                                      {"constraint_violation_tolerance", tolerance}});
  const int n = problem.dimensions().variables;
  ASSERT_NE(solver->solve(problem, Eigen::VectorXd::Zero(n)).status, NlpStatus::NumericalFailure);
  Eigen::VectorXd x = solver->result().x, y_g = solver->result().y_g, y_x = solver->result().y_x;
  std::size_t total = 0;
  int usable = 0;
  for (int tick = 0; tick < 30; ++tick) {
    const int s1 = UnicycleMpcProblem::stateIndex(1);
    problem.setInitialState(x(s1) + 0.003, x(s1 + 1), x(s1 + 2) - 0.002);
    UnicycleMpcProblem::shiftOneKnot(x);
    UnicycleMpcProblem::shiftOneKnot(y_x);
    UnicycleMpcProblem::shiftMultipliersOneKnot(y_g);
    std::size_t count = 0;
    {
      telewalk::testing::AllocationCounter counter;
      const NlpResult& r = solver->solve(problem, NlpInitialGuess{&x, &y_g, &y_x});
      count = counter.count();
      usable += r.status == NlpStatus::Solved || r.status == NlpStatus::RealTimeIteration ? 1 : 0;
    }
    EXPECT_EQ(count, 0u) << "tick " << tick;
    total += count;
    x = solver->result().x;
    y_g = solver->result().y_g;
    y_x = solver->result().y_x;
  }
  EXPECT_EQ(usable, 30);
  EXPECT_EQ(total, 0u);
}

TEST(SqpAllocation, FullSolvesWithTheExactHessian) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  expectNoAllocation(true, 0);
}

TEST(SqpAllocation, FullSolvesWithGaussNewton) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  expectNoAllocation(false, 0);
}

TEST(SqpAllocation, RealTimeIterations) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  expectNoAllocation(false, 1);
  expectNoAllocation(true, 2);
}

}  // namespace
}  // namespace telewalk::nlp
