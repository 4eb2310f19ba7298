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
#include <iostream>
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

double sumOfNormalForces(const Eigen::VectorXd& x, int k) {
  double fz = 0.0;
  for (int foot = 0; foot < 2; ++foot)
    for (int i = 0; i < 4; ++i) fz += x(CentroidalMpcProblem::forceIndex(k, foot, i) + 2);
  return fz;
}

TEST(CentroidalMpcProblem, StandingHoldsTheWeightWithEveryBackend) {
  const int knots = 3;  // NLopt's SLSQP is dense and slow: a short horizon keeps the test fast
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
    for (int k = 0; k < knots; ++k) EXPECT_NEAR(sumOfNormalForces(r.x, k), weight, 1e-6 * weight) << name << " knot " << k;
    for (int k = 0; k <= knots; ++k)
      EXPECT_LT(r.x.segment<3>(CentroidalMpcProblem::stateIndex(k) + 6).norm(), 1e-6) << name << " knot " << k;
    CentroidalMpcSolution out;
    problem.extractSolution(r.x, out);
    EXPECT_NEAR((out.foot_force_W[0] + out.foot_force_W[1]).z(), weight, 1e-6 * weight) << name;
  }
}

constexpr int kWalkKnots = 8, kWalkSingleSupportKnots = 4;
constexpr double kWalkSpeed_m_s = 0.3;

nlp::NlpResult solveFromColdGuess(const char* name, CentroidalMpcProblem& problem) {
  Eigen::VectorXd guess;
  problem.initialGuess(guess);
  auto s = solver(name);
  return s->solve(problem, {&guess, nullptr, nullptr});
}

TEST(CentroidalMpcProblem, WalkingSqpAndIpoptReachTheSameOptimum) {
  const CentroidalMpcOptions o = smallOptions(kWalkKnots);
  CentroidalMpcProblem problem(o, icubModel());
  ASSERT_EQ(problem.setInput(walkingInput(kWalkKnots, kWalkSingleSupportKnots, kWalkSpeed_m_s, o.knot_interval_s)), "");
  const nlp::NlpResult sqp = solveFromColdGuess("sqp", problem);
  const nlp::NlpResult ipopt = solveFromColdGuess("ipopt", problem);
  ASSERT_TRUE(sqp.isSolutionUsable()) << sqp.message;
  ASSERT_TRUE(ipopt.isSolutionUsable()) << ipopt.message;
  EXPECT_NEAR(sqp.objective, ipopt.objective, 1e-6 * std::abs(ipopt.objective));
  for (const nlp::NlpResult* r : {&sqp, &ipopt}) {
    EXPECT_LE(r->residuals.constraint_violation, 1e-6);
    EXPECT_LE(r->residuals.bound_violation, 1e-6);
  }
  // While the right foot swings its corners carry nothing, and the left foot carries the robot.
  CentroidalMpcSolution out;
  problem.extractSolution(sqp.x, out);
  EXPECT_FALSE(out.foot_in_contact[1]);
  EXPECT_EQ(out.foot_force_W[1].norm(), 0.0);
  EXPECT_GT(out.foot_force_W[0].z(), 0.5 * 33.0 * 9.81);
  // The torque about the sole origin keeps the CoP inside the sole: |tau_y / f_z| within its length.
  const double cop_x = -out.foot_torque_W[0].y() / out.foot_force_W[0].z();
  EXPECT_GE(cop_x, -0.068 - 1e-9);
  EXPECT_LE(cop_x, 0.131 + 1e-9);
  // The CoM moves forward as the reference does, and the interpolated state meets the knots.
  EXPECT_GT(out.com_W.back().x(), out.com_W.front().x() + 0.5 * kWalkSpeed_m_s * kWalkKnots * o.knot_interval_s);
  Eigen::Vector3d c, v, l;
  problem.stateAt(sqp.x, 3 * o.knot_interval_s, c, v, l);
  EXPECT_LT((c - out.com_W[3]).norm(), 1e-9);
  EXPECT_LT((v - out.com_velocity_W[3]).norm(), 1e-9);
  EXPECT_LT((l - out.angular_momentum_W[3]).norm(), 1e-9);
}

// The adjusted footstep's offset (x, y) in its nominal frame after a solve with the CoM velocity
// disturbed by `push`.
Eigen::Vector2d stepAfterPush(const Eigen::Vector3d& push_m_s) {
  const CentroidalMpcOptions o = smallOptions(kWalkKnots);
  CentroidalMpcProblem problem(o, icubModel());
  CentroidalMpcInput in = walkingInput(kWalkKnots, kWalkSingleSupportKnots, kWalkSpeed_m_s, o.knot_interval_s);
  in.com_velocity_W += push_m_s;
  EXPECT_EQ(problem.setInput(in), "");
  const nlp::NlpResult r = solveFromColdGuess("sqp", problem);
  EXPECT_TRUE(r.isSolutionUsable()) << r.message;
  CentroidalMpcSolution out;
  problem.extractSolution(r.x, out);
  EXPECT_NEAR((out.footstep_position_W[1] - in.footsteps[1].position_W).head<2>().norm(), out.step_adjustment[0].norm(), 1e-12);
  return out.step_adjustment[0];
}

TEST(CentroidalMpcProblem, StepAdjustmentAbsorbsAPush) {
  const Eigen::Vector2d undisturbed = stepAfterPush(Eigen::Vector3d::Zero());
  const Eigen::Vector2d forward = stepAfterPush({0.3, 0.0, 0.0});
  const Eigen::Vector2d backward = stepAfterPush({-0.3, 0.0, 0.0});
  const Eigen::Vector2d rightward = stepAfterPush({0.0, -0.2, 0.0});
  std::cout << "step adjustment: undisturbed " << undisturbed.transpose() << ", forward " << forward.transpose()
            << ", backward " << backward.transpose() << ", rightward " << rightward.transpose() << "\n";
  EXPECT_GT(forward.x(), undisturbed.x() + 0.01);
  EXPECT_LT(backward.x(), undisturbed.x() - 0.01);
  EXPECT_LT(rightward.y(), undisturbed.y() - 0.01);
}

// The next tick's input: the schedule and references one knot on (the last repeated), the state
// measured where the solution put knot 1.
CentroidalMpcInput nextTick(const CentroidalMpcInput& in, const Eigen::VectorXd& x) {
  CentroidalMpcInput next = in;
  const std::size_t N = in.contact.size();
  for (std::size_t k = 0; k < N; ++k) next.contact[k] = in.contact[std::min(k + 1, N - 1)];
  for (std::size_t k = 0; k <= N; ++k) {
    next.com_reference_W[k] = in.com_reference_W[std::min(k + 1, N)];
    next.com_velocity_reference_W[k] = in.com_velocity_reference_W[std::min(k + 1, N)];
  }
  const int s1 = CentroidalMpcProblem::stateIndex(1);
  next.com_W = x.segment<3>(s1);
  next.com_velocity_W = x.segment<3>(s1 + 3);
  next.angular_momentum_W = x.segment<3>(s1 + 6);
  return next;
}

TEST(CentroidalMpcProblem, ShiftedWarmStartLandsNextToTheOptimum) {
  const CentroidalMpcOptions o = smallOptions(kWalkKnots);
  CentroidalMpcProblem problem(o, icubModel());
  const CentroidalMpcInput first = walkingInput(kWalkKnots, kWalkSingleSupportKnots, kWalkSpeed_m_s, o.knot_interval_s);
  ASSERT_EQ(problem.setInput(first), "");
  const nlp::NlpResult solved = solveFromColdGuess("sqp", problem);
  ASSERT_TRUE(solved.isSolutionUsable()) << solved.message;
  Eigen::VectorXd x = solved.x, y_g = solved.y_g, y_x = solved.y_x;
  problem.shiftOneKnot(x);
  problem.shiftConstraintMultipliers(y_g);
  problem.shiftBoundMultipliers(y_x);
  // Knot k of the shifted guess is knot k + 1 of the solution; the last knot and forces repeat.
  EXPECT_EQ(x.segment<9>(CentroidalMpcProblem::stateIndex(2)), solved.x.segment<9>(CentroidalMpcProblem::stateIndex(3)));
  EXPECT_EQ(x.segment<9>(CentroidalMpcProblem::stateIndex(kWalkKnots)),
            solved.x.segment<9>(CentroidalMpcProblem::stateIndex(kWalkKnots)));
  EXPECT_EQ(x.segment<24>(CentroidalMpcProblem::forceIndex(kWalkKnots - 1, 0, 0)),
            solved.x.segment<24>(CentroidalMpcProblem::forceIndex(kWalkKnots - 1, 0, 0)));
  EXPECT_EQ(x.tail<4>(), solved.x.tail<4>());
  ASSERT_EQ(problem.setInput(nextTick(first, solved.x)), "");
  auto warm = solver("sqp");
  const nlp::NlpResult& w = warm->solve(problem, {&x, &y_g, &y_x});
  ASSERT_TRUE(w.isSolutionUsable()) << w.message;
  const nlp::NlpResult cold = solveFromColdGuess("sqp", problem);
  ASSERT_TRUE(cold.isSolutionUsable()) << cold.message;
  EXPECT_NEAR(w.objective, cold.objective, 1e-6 * std::abs(cold.objective));
  EXPECT_LE(w.iterations, cold.iterations);
  // One real-time iteration from the shifted guess lands next to the optimum (the problem is nearly
  // quadratic: bilinear torque rows only), one from the cold guess does not.
  auto rti = nlp::makeNlpSolver("sqp", {{"real_time_iterations", std::int64_t{1}}});
  const nlp::NlpResult& w1 = rti->solve(problem, {&x, &y_g, &y_x});
  const double warm_rti = w1.objective, warm_rti_violation = w1.residuals.constraint_violation;
  Eigen::VectorXd cold_guess;
  problem.initialGuess(cold_guess);
  auto rti_cold = nlp::makeNlpSolver("sqp", {{"real_time_iterations", std::int64_t{1}}});
  const nlp::NlpResult& c1 = rti_cold->solve(problem, {&cold_guess, nullptr, nullptr});
  std::cout << "objective: optimum " << cold.objective << ", one RTI step warm " << warm_rti << ", cold " << c1.objective
            << " (violation " << c1.residuals.constraint_violation << "); iterations warm " << w.iterations << ", cold "
            << cold.iterations << "\n";
  EXPECT_NEAR(warm_rti, cold.objective, 0.01 * cold.objective);
  EXPECT_GT(std::abs(c1.objective - cold.objective), 2.0 * std::abs(warm_rti - cold.objective));
  EXPECT_LT(warm_rti_violation, 0.5 * c1.residuals.constraint_violation);
  // A landed step: the second slot's offset moves to the first, the freed slot restarts at 0.
  Eigen::VectorXd landed = solved.x;
  landed.tail<2>() = Eigen::Vector2d(0.01, -0.02);
  problem.shiftOneKnot(landed, 1);
  EXPECT_EQ(landed.segment<2>(problem.stepIndex(0)), Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(landed.segment<2>(problem.stepIndex(1)), Eigen::Vector2d::Zero());
}

TEST(CentroidalMpcProblem, RefusesInputsThatDoNotFit) {
  CentroidalMpcProblem problem(smallOptions(4), icubModel());
  CentroidalMpcInput in = walkingInput(4, 2, 0.3, 0.1);
  CentroidalMpcInput bad = in;
  bad.contact.pop_back();
  EXPECT_THAT(problem.setInput(bad), HasSubstr("contact: expected 4 knots"));
  bad = in;
  bad.contact[1] = {1, -1};  // footstep 1 is the right foot's
  EXPECT_THAT(problem.setInput(bad), HasSubstr("is not on the left foot"));
  bad = in;
  bad.contact[2] = {0, 5};
  EXPECT_THAT(problem.setInput(bad), HasSubstr("out of range"));
  bad = in;
  bad.com_reference_W[3].x() = std::nan("");
  EXPECT_THAT(problem.setInput(bad), HasSubstr("not finite"));
  bad = in;
  bad.footsteps.push_back({Foot::Left, {0.4, 0.07, 0.0}, 0.0, true});
  bad.footsteps.push_back({Foot::Right, {0.6, -0.07, 0.0}, 0.0, true});
  EXPECT_THAT(problem.setInput(bad), HasSubstr("3 adjustable footsteps, the problem has 2 slots"));
  EXPECT_EQ(problem.setInput(in), "");
}

TEST(CentroidalMpcProblem, RecordFamilyRebuildsTheSameProblem) {
  registerCentroidalMpcFamily();
  CentroidalMpcProblem problem(smallOptions(5), icubModel());
  CentroidalMpcInput in = walkingInput(5, 2, 0.3, 0.1);
  in.footsteps[1].yaw_rad = 0.2;
  ASSERT_EQ(problem.setInput(in), "");
  const std::vector<double> parameters = problem.toParameters();
  auto rebuilt = nlp::makeFamilyProblem("centroidal_mpc", parameters);
  const nlp::NlpDimensions a = problem.dimensions(), b = rebuilt->dimensions();
  ASSERT_EQ(a.variables, b.variables);
  ASSERT_EQ(a.constraints, b.constraints);
  ASSERT_EQ(a.jacobian_nonzeros, b.jacobian_nonzeros);
  Eigen::VectorXd x;
  problem.initialGuess(x);
  x.array() += 0.01;
  double fa = 0, fb = 0;
  Eigen::VectorXd ga(a.constraints), gb(a.constraints);
  ASSERT_TRUE(problem.cost(x, fa) && rebuilt->cost(x, fb));
  ASSERT_TRUE(problem.constraints(x, ga) && rebuilt->constraints(x, gb));
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ga, gb);
  std::vector<double> truncated = parameters;
  truncated.pop_back();
  EXPECT_THROW(nlp::makeFamilyProblem("centroidal_mpc", truncated), std::invalid_argument);
  std::vector<double> extra = parameters;
  extra.push_back(0.0);
  EXPECT_THROW(nlp::makeFamilyProblem("centroidal_mpc", extra), std::invalid_argument);
  EXPECT_THROW(nlp::registerProblemFamily("hs071", nullptr), std::invalid_argument);
}

TEST(CentroidalMpcOptions, ShippedTableLoadsWithTheDefaults) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  const CentroidalMpcOptions o = CentroidalMpcOptions::fromConfig(file.root().table("centroidal_mpc"));
  const CentroidalMpcOptions d;
  EXPECT_EQ(o.knot_interval_s, d.knot_interval_s);
  EXPECT_EQ(o.horizon_knots, d.horizon_knots);
  EXPECT_EQ(o.adjustable_footsteps, d.adjustable_footsteps);
  EXPECT_EQ(o.com_weight, d.com_weight);
  EXPECT_EQ(o.com_velocity_weight, d.com_velocity_weight);
  EXPECT_EQ(o.angular_momentum_weight, d.angular_momentum_weight);
  EXPECT_EQ(o.force_weight, d.force_weight);
  EXPECT_EQ(o.force_rate_weight, d.force_rate_weight);
  EXPECT_EQ(o.step_adjustment_weight, d.step_adjustment_weight);
  EXPECT_EQ(o.min_normal_force_n, d.min_normal_force_n);
  EXPECT_EQ(o.step_box_half_length_m, d.step_box_half_length_m);
  EXPECT_EQ(o.step_box_half_width_m, d.step_box_half_width_m);
  EXPECT_EQ(o.solver, d.solver);
  EXPECT_EQ(d.validate(), "");
}

TEST(CentroidalMpcOptions, RefusesBadValuesNamingFileLineAndKey) {
  struct Case {
    const char* line;
    const char* key;
  };
  const Case cases[] = {
      {"force_weight = 0.0", "centroidal_mpc.force_weight"},
      {"step_adjustment_weight = -1.0", "centroidal_mpc.step_adjustment_weight"},
      {"knot_interval_s = nan", "centroidal_mpc.knot_interval_s"},
      {"horizon_knots = 0", "centroidal_mpc.horizon_knots"},
      {"adjustable_footsteps = 3", "centroidal_mpc.adjustable_footsteps"},
      {"com_weight = [1.0, 2.0]", "centroidal_mpc.com_weight"},
      {"com_velocity_weight = [1.0, -2.0, 1.0]", "centroidal_mpc.com_velocity_weight"},
      {"angular_momentum_weight = inf", "centroidal_mpc.angular_momentum_weight"},
      {"step_box_half_width_m = 2.0", "centroidal_mpc.step_box_half_width_m"},
      {"solver = \"nope\"", "centroidal_mpc.solver"},
      {"horizon = 15", "centroidal_mpc.horizon"},
  };
  for (const Case& c : cases) {
    const std::string text = std::string("[centroidal_mpc]\nmin_normal_force_n = 1.0\n") + c.line + "\n";
    const auto file = io::ConfigFile::parse(text, "bad.toml");
    try {
      (void)CentroidalMpcOptions::fromConfig(file.root().table("centroidal_mpc"));
      ADD_FAILURE() << c.line << ": accepted";
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.file(), "bad.toml") << c.line;
      EXPECT_THAT(e.what(), HasSubstr(c.key)) << c.line;
      EXPECT_EQ(e.line(), 3) << c.line;
    }
  }
  const auto settings = io::ConfigFile::parse("[centroidal_mpc.solver_settings]\nno_such_key = 1\n", "bad.toml");
  EXPECT_THROW(CentroidalMpcOptions::fromConfig(settings.root().table("centroidal_mpc")), io::ConfigError);
  CentroidalMpcOptions o;
  o.force_rate_weight = -1.0;
  EXPECT_THAT(o.validate(), HasSubstr("force_rate_weight"));
  EXPECT_THROW(CentroidalMpcProblem(o, icubModel()), std::invalid_argument);
  CentroidalModel m = icubModel();
  m.friction = 0.0;
  EXPECT_THROW(CentroidalMpcProblem(CentroidalMpcOptions{}, m), std::invalid_argument);
  EXPECT_THAT(CentroidalModel{}.validate(), HasSubstr("span no area"));  // corners must be given
}

}  // namespace
}  // namespace telewalk::control
