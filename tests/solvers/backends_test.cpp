// Every backend against known solutions, with a tolerance stated per backend.
#include "solvers/registry.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

namespace telewalk::qp {
namespace {

using testing::KnownQpSpec;
using testing::makeKnownQp;

struct BackendCase {
  const char* name;
  double x_tolerance;  // |x - x*|_inf
  bool must_solve;     // status must be Solved at the backend's default acceptance tolerances
};

// active-set: exact to 1e-9. ipopt: interior point, tol 1e-9 -> x within 1e-6.
// nlopt-slsqp: x within 1e-6. ceres: penalty method (w = 1e10) -> x within 1e-4, status may be
// NumericalFailure at the default 1e-6 acceptance (honest residuals), so only x is checked.
const BackendCase kCases[] = {
    {"active-set", 1e-9, true},
    {"ipopt", 1e-6, true},
    {"nlopt-slsqp", 1e-6, true},
    {"ceres", 1e-4, false},
};

class Backend : public ::testing::TestWithParam<BackendCase> {};

TEST_P(Backend, MatchesKnownSolutions) {
  const BackendCase c = GetParam();
  auto solver = makeSolver(c.name);
  std::mt19937 rng(2024);
  for (int t = 0; t < 20; ++t) {
    KnownQpSpec spec;
    spec.n = 4 + t % 10;
    spec.m_eq = t % 3;
    spec.m_ineq = 2 + t % 5;
    spec.active_fraction = 0.4;
    const auto k = makeKnownQp(rng, spec);
    solver->resetWarmStart();
    const QpResult& r = solver->solve(k.problem);
    SCOPED_TRACE(std::string(c.name) + " problem " + std::to_string(t) + ": " + r.message);
    if (c.must_solve) {
      ASSERT_EQ(r.status, QpStatus::Solved);
    } else {
      ASSERT_NE(r.status, QpStatus::InvalidInput);
    }
    EXPECT_LE((r.x - k.x).cwiseAbs().maxCoeff(), c.x_tolerance);
    EXPECT_NEAR(r.objective, k.objective, 10 * c.x_tolerance * std::max(1.0, std::abs(k.objective)));
    if (r.status == QpStatus::Solved) {
      // Solved is only ever reported with residuals inside the acceptance tolerance.
      EXPECT_LE(r.residuals.primal, 1e-6 * std::max(1.0, k.problem.lbA.cwiseAbs().maxCoeff() + 10));
    }
  }
}

TEST_P(Backend, InvalidInputIsRejectedBeforeTheBackend) {
  auto solver = makeSolver(GetParam().name);
  QpProblem p(2, 0);
  p.H.setIdentity();
  p.g(0) = std::nan("");
  const QpResult& r = solver->solve(p);
  EXPECT_EQ(r.status, QpStatus::InvalidInput);
  EXPECT_NE(r.message.find("g(0) is not finite"), std::string::npos) << r.message;
}

TEST_P(Backend, NeverSolvedOnAnInfeasibleProblem) {
  auto solver = makeSolver(GetParam().name);
  QpProblem p(2, 1);
  p.H.setIdentity();
  p.A << 1, 1;
  p.lbA << 10;
  p.ubA << 10;
  p.lb << 0, 0;
  p.ub << 1, 1;
  const QpResult& r = solver->solve(p);
  EXPECT_NE(r.status, QpStatus::Solved) << r.message;
}

INSTANTIATE_TEST_SUITE_P(AllBackends, Backend, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BackendCase>& info) {
                           std::string s = info.param.name;
                           for (char& ch : s) if (ch == '-') ch = '_';
                           return s;
                         });

TEST(Ipopt, ReportsInfeasible) {
  auto solver = makeSolver("ipopt");
  QpProblem p(2, 1);
  p.H.setIdentity();
  p.A << 1, 1;
  p.lbA << 10;
  p.ubA << 10;
  p.lb << 0, 0;
  p.ub << 1, 1;
  EXPECT_EQ(solver->solve(p).status, QpStatus::Infeasible) << solver->result().message;
}

TEST(Backends, WholeBodyShapedProblemAgrees) {
  std::mt19937 rng(77);
  testing::WholeBodySequence seq(rng, 35, 15, true);
  auto reference = makeSolver("active-set");
  const QpResult ref = reference->solve(seq.problem);
  ASSERT_EQ(ref.status, QpStatus::Solved) << ref.message;
  for (const char* name : {"ipopt", "nlopt-slsqp"}) {
    auto solver = makeSolver(name);
    const QpResult& r = solver->solve(seq.problem);
    EXPECT_EQ(r.status, QpStatus::Solved) << name << ": " << r.message;
    EXPECT_LE((r.x - ref.x).cwiseAbs().maxCoeff(), 1e-5) << name;
  }
}

}  // namespace
}  // namespace telewalk::qp
