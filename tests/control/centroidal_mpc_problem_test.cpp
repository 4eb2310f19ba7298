// Issue 26: the centroidal MPC's NLP. Hand-written derivatives against central differences; a standing
// problem holds the weight with every backend; a walking-like problem with an adjustable footstep
// solved by sqp and ipopt to the same objective; a push absorbed by the step adjustment; options.
#include "control/reduced/centroidal_mpc_problem.hpp"

#include "io/config.hpp"
#include "solvers/nlp/derivative_check.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace telewalk::control {
namespace {

using ::testing::HasSubstr;

// The iCub's sole rectangles (models/icub/robot.toml [contact]), 33 kg.
CentroidalModel icubModel() {
  return CentroidalModel::fromSoleRectangles(33.0, 0.5, {-0.068, 0.131}, {-0.045, 0.053}, {-0.068, 0.131},
                                             {-0.053, 0.045});
}

CentroidalMpcOptions smallOptions(int knots) {
  CentroidalMpcOptions o;
  o.horizon_knots = knots;
  return o;
}

constexpr double kComHeight_m = 0.53;

// Double support on both feet for the whole horizon, the CoM reference constant over the middle of
// the two soles (x = (-0.068 + 0.131) / 2, y = 0), where the weight split evenly over the eight
// corners makes no torque: the static equilibrium is the optimum, and only it holds the weight exactly.
CentroidalMpcInput standingInput(int knots) {
  CentroidalMpcInput in;
  in.resize(knots);
  in.footsteps[0].position_W = {0.0, 0.07, 0.0};
  in.footsteps[1].position_W = {0.0, -0.07, 0.0};
  in.com_W = {0.0315, 0.0, kComHeight_m};
  for (auto& c : in.com_reference_W) c = in.com_W;
  return in;
}

// Left stance for the first `single` knots while the right foot swings, then double support with the
// right foot on the next footstep (adjustable, 0.2 m ahead); the CoM reference moves forward at
// `speed` m/s. Footsteps: 0 left (fixed), 1 right (adjustable).
CentroidalMpcInput walkingInput(int knots, int single, double speed_m_s, double dt_s) {
  CentroidalMpcInput in;
  in.resize(knots);
  in.footsteps[0].position_W = {0.0, 0.07, 0.0};
  in.footsteps[1] = {Foot::Right, {0.2, -0.07, 0.0}, 0.0, true};
  in.com_W = {0.03, 0.03, kComHeight_m};
  in.com_velocity_W = {speed_m_s, 0.0, 0.0};
  for (int k = 0; k <= knots; ++k) {
    in.com_reference_W[static_cast<std::size_t>(k)] = in.com_W + Eigen::Vector3d(speed_m_s * k * dt_s, -0.03 * k / knots, 0.0);
    in.com_velocity_reference_W[static_cast<std::size_t>(k)] = {speed_m_s, 0.0, 0.0};
  }
  for (int k = 0; k < knots; ++k) in.contact[static_cast<std::size_t>(k)] = {0, k < single ? -1 : 1};
  return in;
}

std::unique_ptr<nlp::NlpSolver> solver(const char* name) {
  qp::SolverSettings s;
  if (std::string(name) == "sqp") s["max_iterations"] = std::int64_t{100};
  return nlp::makeNlpSolver(name, s);
}

TEST(CentroidalMpcProblem, DerivativesMatchCentralDifferences) {
  std::mt19937 rng(26);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const int slots : {0, 1, 2}) {
    CentroidalMpcOptions o = smallOptions(4);
    o.adjustable_footsteps = slots;
    CentroidalMpcProblem problem(o, icubModel());
    CentroidalMpcInput in = walkingInput(4, 2, 0.3, o.knot_interval_s);
    in.footsteps[1].yaw_rad = 0.3;  // a turned footstep: R(yaw) in the corners and the friction axes
    if (slots == 0) in.footsteps[1].adjustable = false;
    if (slots == 2) {  // the left foot lifts and lands on a second adjustable footstep at the last knot
      in.footsteps.push_back({Foot::Left, {0.4, 0.07, 0.0}, -0.2, true});
      in.contact[3] = {2, 1};
    }
    ASSERT_EQ(problem.setInput(in), "");
    const int n = problem.dimensions().variables, m = problem.dimensions().constraints;
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd x(n), y(m);
      for (int j = 0; j < n; ++j) x(j) = 2.0 * u(rng);
      for (int i = 0; i < m; ++i) y(i) = u(rng);
      const nlp::DerivativeCheckReport report = nlp::checkDerivatives(problem, x, 1e-6, &y);
      EXPECT_TRUE(report.passed) << "slots " << slots << ": " << report.message;
      EXPECT_LE(report.gauss_newton_cost_error, 1e-12);
    }
  }
}

double sumOfNormalForces(const CentroidalMpcProblem& p, const Eigen::VectorXd& x, int k) {
  double fz = 0.0;
  for (int foot = 0; foot < 2; ++foot)
    for (int i = 0; i < 4; ++i) fz += x(CentroidalMpcProblem::forceIndex(k, foot, i) + 2);
  (void)p;
  return fz;
}

TEST(CentroidalMpcProblem, StandingHoldsTheWeightWithEveryBackend) {
  const int knots = 5;
  for (const char* name : {"sqp", "ipopt", "nlopt-slsqp"}) {
    CentroidalMpcProblem problem(smallOptions(knots), icubModel());
    ASSERT_EQ(problem.setInput(standingInput(knots)), "");
    Eigen::VectorXd guess;
    problem.initialGuess(guess);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k <= knots; ++k)  // far from the answer: states off by up to 2 cm, forces by 20 N
      for (int a = 0; a < 9; ++a) guess(CentroidalMpcProblem::stateIndex(k) + a) += 0.02 * u(rng);
    for (int k = 0; k < knots; ++k)
      for (int j = 0; j < CentroidalMpcProblem::kForceSize; ++j)
        guess(CentroidalMpcProblem::forceIndex(k, 0, 0) + j) += 20.0 * u(rng);
    auto s = solver(name);
    const nlp::NlpResult& r = s->solve(problem, {&guess, nullptr, nullptr});
    ASSERT_TRUE(r.isSolutionUsable()) << name << ": " << r.message;
    const double weight = 33.0 * 9.81;
    // Standing still, the forces hold the weight at every knot (the CoM neither falls nor rises).
    for (int k = 0; k < knots; ++k) EXPECT_NEAR(sumOfNormalForces(problem, r.x, k), weight, 1e-6 * weight) << name << " knot " << k;
    for (int k = 0; k <= knots; ++k)
      EXPECT_LT(r.x.segment<3>(CentroidalMpcProblem::stateIndex(k) + 6).norm(), 1e-6) << name << " knot " << k;
    CentroidalMpcSolution out;
    problem.extractSolution(r.x, out);
    EXPECT_NEAR((out.foot_force_W[0] + out.foot_force_W[1]).z(), weight, 1e-6 * weight) << name;
  }
}

}  // namespace
}  // namespace telewalk::control
