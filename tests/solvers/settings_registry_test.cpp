// Registry names, unknown names, and Options::fromSettings validation for each backend.
#include "solvers/active_set_solver.hpp"
#include "solvers/ceres_solver.hpp"
#include "solvers/ipopt_solver.hpp"
#include "solvers/nlopt_solver.hpp"
#include "solvers/registry.hpp"

#include <gtest/gtest.h>

namespace telewalk::qp {
namespace {

TEST(Registry, KnowsTheFourBackends) {
  const auto names = registeredSolvers();
  ASSERT_EQ(names.size(), 4u);
  EXPECT_EQ(names[0], "active-set");
  EXPECT_EQ(names[1], "ipopt");
  EXPECT_EQ(names[2], "nlopt-slsqp");
  EXPECT_EQ(names[3], "ceres");
  for (const auto& n : names) {
    auto s = makeSolver(n);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->name(), n);
  }
}

TEST(Registry, UnknownNameListsKnownNames) {
  try {
    makeSolver("qpoases");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("qpoases"), std::string::npos);
    EXPECT_NE(msg.find("active-set, ipopt, nlopt-slsqp, ceres"), std::string::npos) << msg;
  }
}

TEST(Registry, BadSettingsThrowWithTheMessage) {
  try {
    makeSolver("active-set", {{"max_iterations", std::int64_t{-1}}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations"), std::string::npos) << e.what();
  }
  // 0 is the active-set solver's automatic limit (1000 + 10 (n + m)); other backends refuse it.
  EXPECT_NO_THROW(makeSolver("active-set", {{"max_iterations", std::int64_t{0}}}));
  EXPECT_THROW(makeSolver("ipopt", {{"max_iterations", std::int64_t{0}}}), std::invalid_argument);
  auto s = makeSolver("active-set", {{"max_iterations", std::int64_t{50}}, {"warm_start", false}});
  EXPECT_FALSE(s->supportsWarmStart());
}

TEST(Options, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(ActiveSetSolver::Options{}.isValid(&error)) << error;
  EXPECT_TRUE(ActiveSetSolver::Options::fromSettings({}, &error).has_value()) << error;
  EXPECT_TRUE(IpoptSolver::Options::fromSettings({}, &error).has_value()) << error;
  EXPECT_TRUE(NloptSlsqpSolver::Options::fromSettings({}, &error).has_value()) << error;
  EXPECT_TRUE(CeresQpSolver::Options::fromSettings({}, &error).has_value()) << error;
}

TEST(Options, UnknownKey) {
  std::string error;
  EXPECT_FALSE(ActiveSetSolver::Options::fromSettings({{"max_iter", std::int64_t{3}}}, &error));
  EXPECT_NE(error.find("unknown key \"max_iter\""), std::string::npos) << error;
  EXPECT_NE(error.find("max_iterations"), std::string::npos) << error;  // known keys are listed
  error.clear();
  EXPECT_FALSE(IpoptSolver::Options::fromSettings({{"bogus", true}}, &error));
  EXPECT_NE(error.find("ipopt: unknown key \"bogus\""), std::string::npos) << error;
}

TEST(Options, WrongType) {
  std::string error;
  EXPECT_FALSE(ActiveSetSolver::Options::fromSettings({{"warm_start", 1.0}}, &error));
  EXPECT_NE(error.find("warm_start: expected a bool, got double 1"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(ActiveSetSolver::Options::fromSettings({{"max_iterations", 2.5}}, &error));
  EXPECT_NE(error.find("max_iterations: expected an integer, got double 2.5"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(NloptSlsqpSolver::Options::fromSettings({{"ftol_rel", std::string("small")}}, &error));
  EXPECT_NE(error.find("ftol_rel: expected a number, got string \"small\""), std::string::npos) << error;
}

TEST(Options, OutOfRange) {
  std::string error;
  EXPECT_FALSE(ActiveSetSolver::Options::fromSettings({{"primal_tolerance", -1e-9}}, &error));
  EXPECT_NE(error.find("active-set: primal_tolerance: expected a value in [1.0000000000000001e-15, 1], got -1.0000000000000001e-09"),
            std::string::npos)
      << error;
  error.clear();
  EXPECT_FALSE(CeresQpSolver::Options::fromSettings({{"max_iterations", std::int64_t{0}}}, &error));
  EXPECT_NE(error.find("max_iterations: expected an integer in [1, 100000000], got 0"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(IpoptSolver::Options::fromSettings({{"linear_solver", std::string("ma99")}}, &error));
  EXPECT_NE(error.find("linear_solver: expected one of {mumps"), std::string::npos) << error;
}

TEST(Options, ValuesAreApplied) {
  std::string error;
  const auto o = ActiveSetSolver::Options::fromSettings(
      {{"max_iterations", std::int64_t{77}}, {"time_limit_s", std::int64_t{2}}, {"proximal_rho", 1e-4}}, &error);
  ASSERT_TRUE(o) << error;
  EXPECT_EQ(o->max_iterations, 77);
  EXPECT_DOUBLE_EQ(o->time_limit_s, 2.0);
  EXPECT_DOUBLE_EQ(o->proximal_rho, 1e-4);
  ActiveSetSolver::Options bad;
  bad.linear_dependence_tolerance = 2.0;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("linear_dependence_tolerance: expected in (0, 1), got 2"), std::string::npos) << error;
  EXPECT_THROW(ActiveSetSolver{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace telewalk::qp
