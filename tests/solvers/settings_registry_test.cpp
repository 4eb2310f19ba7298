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

// A backend from outside the built-in table: the active-set method under another name, with a counter,
// so the test can see that makeSolver() built this factory's object and that solve() ran through it.
class CountingBackend final : public QpSolver {
 public:
  static inline int solves = 0;
  std::string_view name() const override { return "counting"; }
  std::string libraryVersion() const override { return inner_.libraryVersion(); }
  void reserve(Eigen::Index n, Eigen::Index m) override { inner_.reserve(n, m); }
  void resetWarmStart() override { inner_.resetWarmStart(); }
  bool supportsWarmStart() const override { return false; }

 protected:
  void solveImpl(const QpProblem& p, QpResult& r) override {
    ++solves;
    const QpResult& in = inner_.solve(p);
    r.status = in.status;
    r.x = in.x;
    r.y_A = in.y_A;
    r.y_bounds = in.y_bounds;
    r.iterations = in.iterations;
    r.message = in.message;
  }
  const CommonOptions& common() const override { return common_; }

 private:
  ActiveSetSolver inner_;
  CommonOptions common_;
};

TEST(Registry, ABackendFromOutsideJoinsWithoutEditingTheTable) {
  registerSolver("counting", [](const SolverSettings& s) {
    if (!s.empty()) throw std::invalid_argument("counting: takes no settings");
    return std::make_unique<CountingBackend>();
  });
  const auto names = registeredSolvers();
  EXPECT_EQ(names.back(), "counting");
  EXPECT_EQ(names.front(), "active-set");
  auto solver = makeSolver("counting");
  ASSERT_EQ(solver->name(), "counting");
  QpProblem p(2, 0);
  p.H.setIdentity();
  p.g << -1, 2;
  p.lb << -10, 0;  // x = (1, 0): the second bound is active
  const QpResult& r = solver->solve(p);
  EXPECT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_EQ(CountingBackend::solves, 1);
  EXPECT_NEAR(r.x[0], 1, 1e-12);
  EXPECT_NEAR(r.x[1], 0, 1e-12);
  EXPECT_THROW(makeSolver("counting", {{"x", 1.0}}), std::invalid_argument);
  // Taken names and malformed names are refused.
  EXPECT_THROW(registerSolver("counting", [](const SolverSettings&) { return std::make_unique<CountingBackend>(); }),
               std::invalid_argument);
  EXPECT_THROW(registerSolver("active-set", [](const SolverSettings&) { return std::make_unique<CountingBackend>(); }),
               std::invalid_argument);
  EXPECT_THROW(registerSolver("bad name", [](const SolverSettings&) { return std::make_unique<CountingBackend>(); }),
               std::invalid_argument);
  EXPECT_THROW(registerSolver("empty", SolverFactory{}), std::invalid_argument);
  // A factory that returns nothing is an error at makeSolver, not a null solver.
  registerSolver("null-factory", [](const SolverSettings&) { return std::unique_ptr<QpSolver>{}; });
  EXPECT_THROW(makeSolver("null-factory"), std::invalid_argument);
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
