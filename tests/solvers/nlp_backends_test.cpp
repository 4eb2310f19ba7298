// Every NLP backend (and the SQP and Ipopt with their quasi-Newton Hessians) on Hock-Schittkowski
// problems with known optima, a bounded Rosenbrock, and an infeasible problem.
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"
#include "solvers/nlp/sqp_solver.hpp"
#include "tests/solvers/nlp_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>

namespace telewalk::nlp {
namespace {

struct Known {
  const char* family;
  std::vector<double> start;
  std::vector<double> x_star;
  double f_star;
};

// Optima: Hock and Schittkowski, "Test Examples for Nonlinear Programming Codes" (1981); HS071's
// digits as printed by Ipopt's own example; HS040: x = (2^-1/3, 2^-1/2, 2^-11/12, 2^-1/4), f = -1/4;
// the bounded Rosenbrock's optimum is derived in problem_families.cpp.
const std::vector<Known>& knownProblems() {
  static const std::vector<Known> k = {
      {"hs071", {1, 5, 5, 1}, {1.0, 4.74299963, 3.82114998, 1.37940829}, 17.0140171451},
      {"hs035", {0.5, 0.5, 0.5}, {4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0}, 1.0 / 9.0},
      {"hs021", {-1, -1}, {2.0, 0.0}, -99.96},
      {"hs040", {0.8, 0.8, 0.8, 0.8}, {std::pow(2.0, -1.0 / 3), std::pow(2.0, -0.5), std::pow(2.0, -11.0 / 12), std::pow(2.0, -0.25)}, -0.25},
      {"rosenbrock_bounded", {-1.2, 1.0}, {0.5, 0.25}, 0.25},
  };
  return k;
}

struct Config {
  const char* label;
  const char* solver;
  SolverSettings settings;
};

// Named in test output by its label (gtest would print the struct's bytes, padding included).
void PrintTo(const Config& c, std::ostream* os) { *os << c.label; }

std::vector<Config> configs() {
  return {
      {"sqp", "sqp", {}},
      {"sqp_bfgs", "sqp", {{"hessian", std::string("bfgs")}}},
      {"ipopt", "ipopt", {}},
      {"ipopt_lbfgs", "ipopt", {{"hessian", std::string("limited-memory")}}},
      {"nlopt_slsqp", "nlopt-slsqp", {}},
  };
}

class KnownOptimum : public ::testing::TestWithParam<Config> {};

TEST_P(KnownOptimum, ReachesTheKnownOptimum) {
  const Config& c = GetParam();
  auto solver = makeNlpSolver(c.solver, c.settings);
  for (const Known& k : knownProblems()) {
    auto problem = makeFamilyProblem(k.family, {});
    const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(k.start.data(), static_cast<Eigen::Index>(k.start.size()));
    const NlpResult& r = solver->solve(*problem, x0);
    ASSERT_EQ(r.status, NlpStatus::Solved) << c.label << " on " << k.family << ": " << r.message;
    EXPECT_NEAR(r.objective, k.f_star, 1e-6 * std::max(1.0, std::abs(k.f_star))) << c.label << " on " << k.family;
    for (std::size_t j = 0; j < k.x_star.size(); ++j)
      EXPECT_NEAR(r.x(static_cast<Eigen::Index>(j)), k.x_star[j], 1e-5 * std::max(1.0, std::abs(k.x_star[j])))
          << c.label << " on " << k.family << ", x(" << j << ")";
    // The acceptance rule itself: the project's residuals at the returned point.
    EXPECT_LE(r.relative_residuals.stationarity, 1e-6) << c.label << " on " << k.family;
    EXPECT_LE(r.residuals.constraint_violation, 1e-6) << c.label << " on " << k.family;
    EXPECT_GT(r.iterations, 0);
    EXPECT_GE(r.solve_time_s, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(NlpBackends, KnownOptimum, ::testing::ValuesIn(configs()),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(NlpBackends, MultiplierSignsFollowTheConvention) {
  // HS035's row x1 + x2 + 2 x3 <= 3 is active at an upper bound: y_g = 2/9 > 0. The bounded
  // Rosenbrock's x1 <= 0.5 is an active upper bound: y_x1 = -df/dx1 = 1 > 0.
  for (const std::string& name : registeredNlpSolvers()) {
    auto solver = makeNlpSolver(name);
    auto hs035 = makeFamilyProblem("hs035", {});
    const NlpResult& a = solver->solve(*hs035, Eigen::VectorXd::Constant(3, 0.5));
    ASSERT_EQ(a.status, NlpStatus::Solved) << name << ": " << a.message;
    EXPECT_NEAR(a.y_g(0), 2.0 / 9.0, 1e-5) << name;
    auto rosenbrock = makeFamilyProblem("rosenbrock_bounded", {});
    const NlpResult& b = solver->solve(*rosenbrock, (Eigen::VectorXd(2) << -1.2, 1.0).finished());
    ASSERT_EQ(b.status, NlpStatus::Solved) << name << ": " << b.message;
    EXPECT_NEAR(b.y_x(0), 1.0, 1e-4) << name;
    EXPECT_NEAR(b.y_x(1), 0.0, 1e-6) << name;
  }
}

TEST(NlpBackends, NoBackendSolvesAnInfeasibleProblem) {
  for (const Config& c : configs()) {
    auto solver = makeNlpSolver(c.solver, c.settings);
    auto problem = makeFamilyProblem("infeasible", {});
    const NlpResult& r = solver->solve(*problem, Eigen::VectorXd::Constant(2, 2.0));
    EXPECT_NE(r.status, NlpStatus::Solved) << c.label;
    if (std::string(c.solver) != "nlopt-slsqp") {
      EXPECT_EQ(r.status, NlpStatus::Infeasible) << c.label << ": " << r.message;
    }
    EXPECT_GT(r.residuals.constraint_violation, 0.1) << c.label;  // the rows cannot both hold
  }
}

TEST(NlpBackends, IterationLimitIsReported) {
  for (const std::string& name : {std::string("sqp"), std::string("ipopt")}) {
    auto solver = makeNlpSolver(name, {{"max_iterations", std::int64_t{2}}});
    auto problem = makeFamilyProblem("rosenbrock_bounded", {});
    const NlpResult& r = solver->solve(*problem, (Eigen::VectorXd(2) << -1.2, 1.0).finished());
    EXPECT_EQ(r.status, NlpStatus::MaxIterations) << name << ": " << r.message;
    EXPECT_EQ(r.iterations, 2) << name;
  }
}

TEST(IpoptNlpSolver, FixedVariablesGetTheirMultipliers) {
  // HS071 with x1 fixed at its optimal value 1 (its lower bound): the same optimum. Ipopt 3.11 takes
  // the fixed variable out and returns 0 for its multiplier; the backend supplies it, so the
  // project's stationarity check passes.
  auto problem = std::make_unique<testing::TamperedProblem>(makeFamilyProblem("hs071", {}));
  problem->on_bounds = [](Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd>,
                          Eigen::Ref<Eigen::VectorXd>) { xl(0) = xu(0) = 1.0; };
  for (const char* name : {"ipopt", "sqp"}) {
    auto solver = makeNlpSolver(name);
    const NlpResult& r = solver->solve(*problem, (Eigen::VectorXd(4) << 1, 5, 5, 1).finished());
    ASSERT_EQ(r.status, NlpStatus::Solved) << name << ": " << r.message;
    EXPECT_NEAR(r.objective, 17.0140171451, 1e-6 * 17.0) << name;
    EXPECT_LT(r.y_x(0), -1e-3) << name;  // the bound pushes x1 up, as the lower bound did
  }
}

TEST(SqpSolver, AnyQpBackendServes) {
  // The QP subproblems through Ipopt instead of the active set: the same optimum.
  // Ipopt's QP answers are accurate to its tol only: tighter than the SQP's tolerance.
  auto solver = makeNlpSolver("sqp", {{"qp_solver", std::string("ipopt")}, {"qp.tol", 1e-12}});
  auto problem = makeFamilyProblem("hs071", {});
  const NlpResult& r = solver->solve(*problem, (Eigen::VectorXd(4) << 1, 5, 5, 1).finished());
  ASSERT_EQ(r.status, NlpStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, 17.0140171451, 1e-6 * 17.0);
  EXPECT_EQ(dynamic_cast<const SqpSolver&>(*solver).qpSolver().name(), "ipopt");
}

TEST(SqpSolver, ReusedOnAnotherProblemOfTheSameSizesWithOtherPatterns) {
  // HS071 with its Jacobian and Hessian triplets declared in reverse order: the same problem to the
  // mathematics, other patterns to the solver's buffers.
  auto reversed = std::make_unique<testing::TamperedProblem>(makeFamilyProblem("hs071", {}));
  reversed->on_jacobian_structure = [](auto rows, auto cols) {
    rows.reverseInPlace();
    cols.reverseInPlace();
  };
  reversed->on_jacobian_values = [](auto values) { values.reverseInPlace(); };
  reversed->on_hessian_structure = [](auto rows, auto cols) {
    rows.reverseInPlace();
    cols.reverseInPlace();
  };
  reversed->on_hessian_values = [](auto values) { values.reverseInPlace(); };
  auto plain = makeFamilyProblem("hs071", {});
  auto solver = makeNlpSolver("sqp");
  const Eigen::VectorXd x0 = (Eigen::VectorXd(4) << 1, 5, 5, 1).finished();
  for (NlpProblem* p : {plain.get(), static_cast<NlpProblem*>(reversed.get()), plain.get()}) {
    const NlpResult& r = solver->solve(*p, x0);
    ASSERT_EQ(r.status, NlpStatus::Solved) << r.message;
    EXPECT_NEAR(r.objective, 17.0140171451, 1e-6 * 17.0);
  }
}

TEST(SqpSolver, RefusesAHessianTheProblemDoesNotGive) {
  auto solver = makeNlpSolver("sqp", {{"hessian", std::string("gauss-newton")}});
  auto problem = makeFamilyProblem("hs071", {});
  const NlpResult& r = solver->solve(*problem, (Eigen::VectorXd(4) << 1, 5, 5, 1).finished());
  EXPECT_EQ(r.status, NlpStatus::InvalidInput);
}

}  // namespace
}  // namespace telewalk::nlp
