// Issue 26: after construction the centroidal MPC's NLP allocates nothing: a new input of the same
// sizes, every callback, the warm-start shift, the outputs, and the SQP's repeated solves.
#include "control/reduced/centroidal_mpc_problem.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

namespace telewalk::control {
namespace {

CentroidalMpcInput walking(int knots, double push_m_s) {
  CentroidalMpcInput in;
  in.resize(knots);
  in.footsteps[0].position_W = {0.0, 0.07, 0.0};
  in.footsteps[1] = {Foot::Right, {0.2, -0.07, 0.0}, 0.1, true};
  in.com_W = {0.03, 0.03, 0.53};
  in.com_velocity_W = {0.3 + push_m_s, 0.0, 0.0};
  for (int k = 0; k <= knots; ++k) {
    in.com_reference_W[static_cast<std::size_t>(k)] = in.com_W + Eigen::Vector3d(0.03 * k, -0.03 * k / knots, 0.0);
    in.com_velocity_reference_W[static_cast<std::size_t>(k)] = {0.3, 0.0, 0.0};
  }
  for (int k = 0; k < knots; ++k) in.contact[static_cast<std::size_t>(k)] = {0, k < knots / 2 ? -1 : 1};
  return in;
}

TEST(CentroidalMpcProblemAlloc, EvaluationsShiftAndSqpSolvesDoNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  CentroidalMpcOptions o;
  o.horizon_knots = 6;
  CentroidalMpcProblem problem(
      o, CentroidalModel::fromSoleRectangles(33.0, 0.5, {-0.068, 0.131}, {-0.045, 0.053}, {-0.068, 0.131}, {-0.053, 0.045}));
  ASSERT_EQ(problem.setInput(walking(6, 0.0)), "");
  const nlp::NlpDimensions d = problem.dimensions();
  Eigen::VectorXd x, xl(d.variables), xu(d.variables), gl(d.constraints), gu(d.constraints), grad(d.variables),
      g(d.constraints), jac(d.jacobian_nonzeros), hess(d.hessian_nonzeros), r(d.residuals),
      rjac(d.residual_jacobian_nonzeros), y = Eigen::VectorXd::Constant(d.constraints, 0.5);
  Eigen::VectorXi rows(d.hessian_nonzeros), cols(d.hessian_nonzeros);
  problem.initialGuess(x);
  CentroidalMpcSolution out;
  problem.extractSolution(x, out);  // sizes its vectors
  auto sqp = nlp::makeNlpSolver("sqp", {{"real_time_iterations", std::int64_t{2}}});
  Eigen::VectorXd guess = x;
  ASSERT_NE(sqp->solve(problem, {&guess, nullptr, nullptr}).status, nlp::NlpStatus::InvalidInput);
  Eigen::VectorXd y_g = sqp->result().y_g, y_x = sqp->result().y_x;
  guess = sqp->result().x;
  const CentroidalMpcInput pushed = walking(6, 0.1);
  for (int tick = 0; tick < 3; ++tick) {
    telewalk::testing::AllocationCounter counter;
    ASSERT_EQ(problem.setInput(pushed), "");
    double f = 0.0;
    problem.bounds(xl, xu, gl, gu);
    problem.hessianStructure(rows, cols);
    EXPECT_TRUE(problem.cost(x, f) && problem.costGradient(x, grad) && problem.constraints(x, g) &&
                problem.jacobianValues(x, jac) && problem.hessianValues(x, 1.0, y, hess) && problem.residuals(x, r) &&
                problem.residualJacobianValues(x, rjac));
    problem.shiftOneKnot(guess, tick == 1 ? 1 : 0);
    problem.shiftConstraintMultipliers(y_g);
    problem.shiftBoundMultipliers(y_x);
    const nlp::NlpResult& result = sqp->solve(problem, {&guess, &y_g, &y_x});
    EXPECT_TRUE(result.status == nlp::NlpStatus::RealTimeIteration || result.status == nlp::NlpStatus::Solved)
        << result.message;
    problem.extractSolution(result.x, out);
    Eigen::Vector3d c, v, l;
    problem.stateAt(result.x, 0.25, c, v, l);
    EXPECT_EQ(counter.count(), 0u) << "tick " << tick;
  }
}

}  // namespace
}  // namespace telewalk::control
