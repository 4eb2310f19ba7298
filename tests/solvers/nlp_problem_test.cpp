// The NLP interface: structure validation, the derivative checker, the project's residuals and the
// "solved" rule, settings and registry.
#include "solvers/nlp/derivative_check.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"
#include "tests/solvers/nlp_test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace telewalk::nlp {
namespace {

using ::testing::HasSubstr;
using testing::TamperedProblem;

std::unique_ptr<TamperedProblem> tampered(const char* family, const std::vector<double>& parameters = {}) {
  return std::make_unique<TamperedProblem>(makeFamilyProblem(family, parameters));
}

std::string structureError(const NlpProblem& problem) {
  NlpStructure s;
  return readStructure(problem, s);
}

TEST(NlpStructure, EveryFamilyIsWellFormed) {
  for (const std::string& family : registeredProblemFamilies()) {
    const std::vector<double> parameters =
        family == "unicycle_mpc" ? UnicycleMpcParameters{}.toVector() : std::vector<double>{};
    EXPECT_EQ(structureError(*makeFamilyProblem(family, parameters)), "") << family;
  }
}

TEST(NlpStructure, RefusesBadSizesBoundsAndSparsity) {
  auto p = tampered("hs071");
  p->on_dimensions = [](NlpDimensions& d) { d.variables = 0; };
  EXPECT_THAT(structureError(*p), HasSubstr("0 variables"));

  p = tampered("hs071");
  p->on_bounds = [](auto xl, auto, auto, auto) { xl(2) = 6.0; };
  EXPECT_THAT(structureError(*p), HasSubstr("variable bound 2: lower 6 > upper 5"));

  p = tampered("hs071");
  p->on_bounds = [](auto, auto, auto gl, auto) { gl(1) = std::nan(""); };
  EXPECT_THAT(structureError(*p), HasSubstr("constraint bound 1 is NaN"));

  p = tampered("hs071");
  p->on_jacobian_structure = [](auto rows, auto) { rows(3) = 2; };
  EXPECT_THAT(structureError(*p), HasSubstr("Jacobian entry 3 at (2, 3) is out of range (2 x 4)"));

  p = tampered("hs071");
  p->on_jacobian_structure = [](auto rows, auto cols) {
    rows(6) = rows(1);
    cols(6) = cols(1);
  };
  EXPECT_THAT(structureError(*p), HasSubstr("Jacobian entries 1 and 6 are both at (0, 1)"));

  p = tampered("hs071");
  p->on_hessian_structure = [](auto rows, auto cols) { std::swap(rows(1), cols(1)); };
  EXPECT_THAT(structureError(*p), HasSubstr("Hessian entry 1 at (0, 1) is above the diagonal"));

  p = tampered("hs071");
  p->on_dimensions = [](NlpDimensions& d) { d.hessian = HessianSource::None; };
  EXPECT_THAT(structureError(*p), HasSubstr("Hessian nonzeros declared with HessianSource::None"));
}

TEST(NlpSolve, InvalidProblemsAndGuessesAreRefusedByEveryBackend) {
  for (const std::string& name : registeredNlpSolvers()) {
    auto solver = makeNlpSolver(name);
    auto p = tampered("hs071");
    p->on_bounds = [](auto, auto xu, auto, auto) { xu(0) = 0.0; };
    const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(4);
    const NlpResult& r = solver->solve(*p, x0);
    EXPECT_EQ(r.status, NlpStatus::InvalidInput) << name;
    EXPECT_THAT(r.message, HasSubstr("variable bound 0: lower 1 > upper 0")) << name;

    auto good = makeFamilyProblem("hs071", {});
    EXPECT_EQ(solver->solve(*good, Eigen::VectorXd::Ones(3)).status, NlpStatus::InvalidInput) << name;
    EXPECT_THAT(solver->result().message, HasSubstr("initial x has size 3, expected 4"));
    Eigen::VectorXd nan_x = x0;
    nan_x(1) = std::nan("");
    EXPECT_EQ(solver->solve(*good, nan_x).status, NlpStatus::InvalidInput) << name;
    const Eigen::VectorXd y_wrong = Eigen::VectorXd::Zero(5);
    EXPECT_EQ(solver->solve(*good, NlpInitialGuess{&x0, &y_wrong, nullptr}).status, NlpStatus::InvalidInput) << name;
  }
}

TEST(NlpSolve, AFailingEvaluationIsANumericalFailure) {
  for (const std::string& name : registeredNlpSolvers()) {
    auto p = tampered("hs071");
    p->fail_cost = true;
    const Eigen::VectorXd x0 = (Eigen::VectorXd(4) << 1, 5, 5, 1).finished();
    auto solver = makeNlpSolver(name);
    const NlpResult& r = solver->solve(*p, x0);
    EXPECT_NE(r.status, NlpStatus::Solved) << name;
    EXPECT_NE(r.status, NlpStatus::InvalidInput) << name;
  }
}

// A backend that claims "solved" at its starting point: the project's residuals must refuse it.
class ClaimsSolved final : public NlpSolver {
 public:
  std::string_view name() const override { return "claims-solved"; }
  std::string libraryVersion() const override { return "none"; }

 protected:
  void solveImpl(NlpProblem&, const NlpStructure&, bool, NlpResult& r) override {
    r.status = NlpStatus::Solved;
    r.message = "claims-solved: trust me";
  }
  const NlpCommonOptions& common() const override { return common_; }

 private:
  NlpCommonOptions common_;
};

TEST(NlpSolve, ABackendsSolvedIsKeptOnlyWhenTheResidualsPass) {
  auto problem = makeFamilyProblem("hs035", {});
  ClaimsSolved solver;
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(3, 0.5);
  const NlpResult& r = solver.solve(*problem, start);
  EXPECT_EQ(r.status, NlpStatus::NumericalFailure);
  EXPECT_THAT(r.message, HasSubstr("residual check failed"));
  EXPECT_GT(r.relative_residuals.stationarity, 1e-3);

  // At the known optimum with its multipliers (grad f = (-2/9, -2/9, -4/9) = -y (1, 1, 2)) it passes.
  const Eigen::VectorXd x_star = (Eigen::VectorXd(3) << 4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0).finished();
  const Eigen::VectorXd y_g = Eigen::VectorXd::Constant(1, 2.0 / 9.0), y_x = Eigen::VectorXd::Zero(3);
  const NlpResult& at_optimum = solver.solve(*problem, NlpInitialGuess{&x_star, &y_g, &y_x});
  EXPECT_EQ(at_optimum.status, NlpStatus::Solved) << at_optimum.message;
  EXPECT_LT(at_optimum.residuals.stationarity, 1e-14);
  EXPECT_NEAR(at_optimum.objective, 1.0 / 9.0, 1e-14);

  // The wrong sign on the active upper row (y < 0 where only an upper bound exists) is refused.
  const Eigen::VectorXd y_wrong = -y_g;
  EXPECT_EQ(solver.solve(*problem, NlpInitialGuess{&x_star, &y_wrong, &y_x}).status, NlpStatus::NumericalFailure);
}

TEST(NlpResiduals, MeasureViolationStationarityAndComplementarity) {
  auto problem = makeFamilyProblem("hs021", {});
  NlpStructure s;
  ASSERT_EQ(readStructure(*problem, s), "");
  NlpResidualWork work;
  NlpResiduals a, r;
  double f = 0.0;
  // x1 = 1 violates its lower bound 2 by 1 and the row 10 x1 - x2 >= 10 by 10 - 10 + x2 = 1 at x2 = 1.
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 1.0, 1.0).finished();
  Eigen::VectorXd y_g = Eigen::VectorXd::Zero(1), y_x = Eigen::VectorXd::Zero(2);
  ASSERT_TRUE(computeNlpResiduals(*problem, s, x, y_g, y_x, work, a, r, f));
  EXPECT_DOUBLE_EQ(a.bound_violation, 1.0);
  EXPECT_DOUBLE_EQ(r.bound_violation, 0.5);  // divided by |bound| = 2
  EXPECT_DOUBLE_EQ(a.constraint_violation, 1.0);
  EXPECT_DOUBLE_EQ(r.constraint_violation, 0.1);  // divided by |bound| = 10
  EXPECT_DOUBLE_EQ(a.stationarity, 2.0);          // grad f = (0.02, 2)
  EXPECT_DOUBLE_EQ(f, 0.01 + 1.0 - 100.0);
  // A multiplier pointing at a bound 3 away: complementarity 3 |y|.
  y_x(1) = 0.5;  // upper bound 50: slack 49
  ASSERT_TRUE(computeNlpResiduals(*problem, s, x, y_g, y_x, work, a, r, f));
  EXPECT_DOUBLE_EQ(a.complementarity, 0.5 * 49.0);
  y_x(1) = std::nan("");
  ASSERT_TRUE(computeNlpResiduals(*problem, s, x, y_g, y_x, work, a, r, f));
  EXPECT_TRUE(std::isinf(a.stationarity));
}

TEST(DerivativeCheck, EveryFamilyPassesAtRandomPoints) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  UnicycleMpcParameters unicycle;
  unicycle.knots = 6;
  for (const std::string& family : registeredProblemFamilies()) {
    const std::vector<double> parameters = family == "unicycle_mpc" ? unicycle.toVector() : std::vector<double>{};
    auto problem = makeFamilyProblem(family, parameters);
    const int n = problem->dimensions().variables;
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd x(n);
      for (int j = 0; j < n; ++j) x(j) = 1.5 + u(rng);
      const DerivativeCheckReport report = checkDerivatives(*problem, x, 1e-6);
      EXPECT_TRUE(report.passed) << family << ": " << report.message;
      EXPECT_GE(report.gradient.row, 0);
    }
  }
}

TEST(DerivativeCheck, FindsAPlantedWrongJacobianEntry) {
  auto p = tampered("hs071");
  p->on_jacobian_values = [](auto values) { values(5) += 1e-3; };  // entry 5: dg_1 / dx_1
  const Eigen::VectorXd x = (Eigen::VectorXd(4) << 1.1, 4.2, 3.3, 1.4).finished();
  const DerivativeCheckReport report = checkDerivatives(*p, x, 1e-6);
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.jacobian.row, 1);
  EXPECT_EQ(report.jacobian.col, 1);
  EXPECT_NEAR(report.jacobian.error, 1e-3 / (2.0 * 4.2), 1e-7);
  EXPECT_THAT(report.message, HasSubstr("worst Jacobian entry (1, 1)"));
  EXPECT_LE(report.hessian.error, 1e-6);  // the Hessian itself is right
}

TEST(DerivativeCheck, FindsAPlantedWrongHessianEntryAndGradient) {
  auto p = tampered("hs040");
  p->on_hessian_values = [](auto values) { values(8) *= 1.01; };  // lower-triangle entry 8: (3, 2)
  const Eigen::VectorXd x = (Eigen::VectorXd(4) << 0.8, 0.7, 0.6, 0.9).finished();
  DerivativeCheckReport report = checkDerivatives(*p, x, 1e-6);
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.hessian.row, 3);
  EXPECT_EQ(report.hessian.col, 2);
  EXPECT_THAT(report.message, HasSubstr("worst Hessian entry (3, 2)"));

  auto q = tampered("rosenbrock_bounded");
  q->on_gradient = [](auto gradient) { gradient(1) *= 1.0 + 1e-4; };
  report = checkDerivatives(*q, Eigen::VectorXd::Constant(2, 0.3), 1e-6);
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.gradient.col, 1);
}

TEST(DerivativeCheck, FindsAnEntryMissingFromTheSparsity) {
  // Declare the unicycle's (p_x row, theta) entry at another column: its true value is then outside
  // the declared pattern.
  UnicycleMpcParameters params;
  params.knots = 3;
  auto p = tampered("unicycle_mpc", params.toVector());
  p->on_jacobian_structure = [](auto, auto cols) { cols(5) = 4; };  // block 0, row 3: (3, 2) -> (3, 4)
  p->on_jacobian_values = [](auto values) { values(5) = 0.0; };       // right for (3, 4)
  Eigen::VectorXd x = Eigen::VectorXd::Constant(5 * params.knots + 3, 0.4);
  const DerivativeCheckReport report = checkDerivatives(*p, x, 1e-6);
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.jacobian.row, 3);
  EXPECT_FALSE(report.jacobian.declared);
  EXPECT_THAT(report.message, HasSubstr("not in the declared sparsity"));
}

TEST(NlpRegistry, NamesSettingsAndErrors) {
  EXPECT_EQ(registeredNlpSolvers(), (std::vector<std::string>{"sqp", "ipopt", "nlopt-slsqp"}));
  for (const std::string& name : registeredNlpSolvers()) {
    auto solver = makeNlpSolver(name, {{"max_iterations", std::int64_t{50}}, {"tolerance", 1e-7}});
    EXPECT_EQ(solver->name(), name);
    EXPECT_FALSE(solver->libraryVersion().empty());
    EXPECT_THROW(makeNlpSolver(name, {{"tolerance", -1.0}}), std::invalid_argument);
    EXPECT_THROW(makeNlpSolver(name, {{"no_such_key", 1.0}}), std::invalid_argument);
  }
  try {
    makeNlpSolver("nope");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("known: sqp, ipopt, nlopt-slsqp"));
  }
  try {
    makeNlpSolver("sqp", {{"constraint_violation_tolerance", 2.0}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("sqp: constraint_violation_tolerance: expected a value in ["));
    EXPECT_THAT(e.what(), HasSubstr("got 2"));
  }
  // qp.<key> goes to the QP backend, which checks it.
  EXPECT_NO_THROW(makeNlpSolver("sqp", {{"qp.max_iterations", std::int64_t{500}}}));
  try {
    makeNlpSolver("sqp", {{"qp.max_iterations", std::int64_t{-5}}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("active-set: max_iterations"));
  }
  EXPECT_THROW(makeNlpSolver("sqp", {{"qp_solver", std::string("nope")}}), std::invalid_argument);
  EXPECT_THROW(makeNlpSolver("sqp", {{"hessian", std::string("newton")}}), std::invalid_argument);
  EXPECT_THROW(makeNlpSolver("ipopt", {{"hessian", std::string("exact")}}), std::invalid_argument);
}

TEST(ProblemFamilies, RefuseBadParameters) {
  EXPECT_THROW(makeFamilyProblem("hs071", {1.0}), std::invalid_argument);
  EXPECT_THROW(makeFamilyProblem("nope", {}), std::invalid_argument);
  std::vector<double> v = UnicycleMpcParameters{}.toVector();
  v[1] = -0.1;
  try {
    makeFamilyProblem("unicycle_mpc", v);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("dt_s"));
  }
  v.pop_back();
  EXPECT_THROW(makeFamilyProblem("unicycle_mpc", v), std::invalid_argument);
}

}  // namespace
}  // namespace telewalk::nlp
