// Warm-start sequences: a problem drifting over 1000 cycles with constraints switching on and off
// keeps matching a cold solve.
#include "solvers/active_set_solver.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

namespace telewalk::qp {
namespace {

void runSequence(bool drift_hessian, int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  testing::WholeBodySequence seq(rng, 35, 15, drift_hessian);
  seq.drift = 0.05;
  ActiveSetSolver warm;
  ActiveSetSolver::Options cold_options;
  cold_options.warm_start = false;
  ActiveSetSolver cold(cold_options);
  const double inf = std::numeric_limits<double>::infinity();
  int changes = 0;
  int last_q = -1;
  for (int k = 0; k < 1000; ++k) {
    seq.step(k);
    // Contacts switching: rows 12..14 alternate between equality and free every 50 cycles;
    // a few joint limits switch on and off.
    const bool contact = (k / 50) % 2 == 0;
    for (int i = 12; i < 15; ++i) {
      if (!contact) {
        seq.problem.lbA(i) = -inf;
        seq.problem.ubA(i) = inf;
      }
    }
    for (int j = 6; j < 10; ++j) {
      const bool limit_on = ((k / 37) + j) % 3 != 0;
      seq.problem.lb(j) = limit_on ? -0.5 : -inf;
      seq.problem.ub(j) = limit_on ? 0.5 : inf;
    }
    const QpResult& w = warm.solve(seq.problem);
    const QpResult& c = cold.solve(seq.problem);
    ASSERT_EQ(w.status, QpStatus::Solved) << "cycle " << k << ": " << w.message;
    ASSERT_EQ(c.status, QpStatus::Solved) << "cycle " << k << ": " << c.message;
    ASSERT_LE((w.x - c.x).cwiseAbs().maxCoeff(), 1e-8) << "cycle " << k;
    ASSERT_LE(w.residuals.primal, 1e-9) << "cycle " << k;
    ASSERT_LE(w.residuals.dual, 1e-9) << "cycle " << k;
    ASSERT_LE(w.residuals.gap, 1e-9) << "cycle " << k;
    if (warm.activeSetSize() != last_q) ++changes;
    last_q = warm.activeSetSize();
  }
  EXPECT_GT(changes, 20) << "the sequence should switch constraints";
}

TEST(WarmStart, DriftingHessianMatchesColdSolve) { runSequence(true, 1); }
TEST(WarmStart, FixedHessianMatchesColdSolve) { runSequence(false, 2); }

TEST(WarmStart, ResetWarmStartGivesTheSameAnswer) {
  std::mt19937 rng(3);
  testing::WholeBodySequence seq(rng, 30, 15, true);
  ActiveSetSolver s;
  const Eigen::VectorXd x1 = s.solve(seq.problem).x;
  s.resetWarmStart();
  const Eigen::VectorXd x2 = s.solve(seq.problem).x;
  EXPECT_LE((x1 - x2).cwiseAbs().maxCoeff(), 1e-12);
  // A size change simply re-reserves.
  testing::WholeBodySequence other(rng, 20, 5, true);
  EXPECT_EQ(s.solve(other.problem).status, QpStatus::Solved);
  EXPECT_EQ(s.solve(seq.problem).status, QpStatus::Solved);
}

}  // namespace
}  // namespace telewalk::qp
