// Regressions for the five active-set bugs of issue 12, each reproduced on its own input, plus the
// automatic iteration limit, the workspace cap, the PSD test and the solve summary.
#include "solvers/active_set_solver.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

namespace telewalk::qp {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

// Bug 1a: assignment LPs (k x k, row and column sums 1, 0 <= x <= 1) have one redundant equality.
// The optimum is a permutation (Birkhoff); the reference is the best of all k! permutations.
TEST(ActiveSetRegression, AssignmentLpWithARedundantRowIsSolved) {
  std::mt19937 rng(2024);
  const int k = 4;
  const int n = k * k;
  int solved = 0;
  for (int t = 0; t < 50; ++t) {
    QpProblem p(n, 2 * k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        p.A(i, i * k + j) = 1.0;      // row sums
        p.A(k + j, i * k + j) = 1.0;  // column sums
      }
    }
    p.lbA.setOnes();
    p.ubA.setOnes();
    p.lb.setZero();
    p.ub.setOnes();
    p.g = testing::randomVector(rng, n, 0.0, 10.0);
    std::vector<int> perm(k);
    std::iota(perm.begin(), perm.end(), 0);
    double best = kInf;
    do {
      double c = 0.0;
      for (int i = 0; i < k; ++i) c += p.g(i * k + perm[i]);
      best = std::min(best, c);
    } while (std::next_permutation(perm.begin(), perm.end()));
    ActiveSetSolver solver;
    const QpResult& r = solver.solve(p);
    EXPECT_EQ(r.status, QpStatus::Solved) << "case " << t << ": " << r.message;
    if (r.status == QpStatus::Solved) {
      EXPECT_NEAR(r.objective, best, 1e-8 * std::max(1.0, std::abs(best))) << "case " << t;
      ++solved;
    }
  }
  EXPECT_EQ(solved, 50);
}

// Bug 1b: H = I, a duplicated equality row, |g| ~ 1e7: x = -g + a (b + a'g) / |a|^2.
TEST(ActiveSetRegression, DuplicatedEqualityWithLargeGradient) {
  std::mt19937 rng(77);
  int solved = 0;
  for (int t = 0; t < 50; ++t) {
    const int n = 5 + t % 10;
    QpProblem p(n, 2);
    p.H.setIdentity();
    p.g = testing::randomVector(rng, n, -1e7, 1e7);
    const Eigen::VectorXd a = testing::randomVector(rng, n);
    p.A.row(0) = a.transpose();
    p.A.row(1) = a.transpose();
    p.lbA.setConstant(testing::uniform(rng, -1.0, 1.0));
    p.ubA = p.lbA;
    const Eigen::VectorXd x = -p.g + a * ((p.lbA(0) + a.dot(p.g)) / a.squaredNorm());
    ActiveSetSolver solver;
    const QpResult& r = solver.solve(p);
    EXPECT_EQ(r.status, QpStatus::Solved) << "case " << t << ": " << r.message;
    if (r.status == QpStatus::Solved) {
      EXPECT_LE((r.x - x).cwiseAbs().maxCoeff(), 1e-9 * x.cwiseAbs().maxCoeff()) << "case " << t;
      ++solved;
    }
  }
  EXPECT_EQ(solved, 50);
}

// Bug 2: an infeasible zero row returned early after the rows were copied; the next solve with the
// same (changed) equality rows reused the old factorization and failed.
TEST(ActiveSetRegression, InfeasibleZeroRowDoesNotPoisonTheNextSolve) {
  std::mt19937 rng(5);
  testing::KnownQpSpec spec;
  spec.n = 8;
  spec.m_eq = 3;
  spec.m_ineq = 4;
  const auto k1 = testing::makeKnownQp(rng, spec);
  ActiveSetSolver solver;
  ASSERT_EQ(solver.solve(k1.problem).status, QpStatus::Solved);
  // The same sizes, other equality rows, and row m-1 a zero row that excludes 0.
  auto k2 = testing::makeKnownQp(rng, spec);
  QpProblem bad = k2.problem;
  bad.A.row(bad.numConstraints() - 1).setZero();
  bad.lbA(bad.numConstraints() - 1) = 1.0;
  bad.ubA(bad.numConstraints() - 1) = kInf;
  const QpResult& r_bad = solver.solve(bad);
  EXPECT_EQ(r_bad.status, QpStatus::Infeasible) << r_bad.message;
  EXPECT_TRUE(r_bad.has_certificate);
  QpProblem good = bad;
  good.lbA(good.numConstraints() - 1) = -1.0;  // the zero row now admits 0
  ActiveSetSolver fresh;
  const QpResult& cold = fresh.solve(good);
  ASSERT_EQ(cold.status, QpStatus::Solved) << cold.message;
  for (int rep = 0; rep < 3; ++rep) {
    const QpResult& r = solver.solve(good);
    ASSERT_EQ(r.status, QpStatus::Solved) << "repeat " << rep << ": " << r.message;
    EXPECT_LE((r.x - cold.x).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Bug 3: NaN multipliers (or x) must never pass the residual check.
TEST(ActiveSetRegression, NonFiniteIterateHasInfiniteResiduals) {
  QpProblem p(2, 1);
  p.H.setIdentity();
  p.A << 1, 1;
  p.lbA << -1;
  p.ubA << 1;
  p.lb << -1, -1;
  p.ub << 1, 1;
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd yA = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd yb = Eigen::VectorXd::Zero(2);
  QpResiduals abs_r, rel_r;
  double f = 0.0;
  computeResiduals(p, x, yA, yb, abs_r, rel_r, f);
  EXPECT_EQ(abs_r.primal, 0.0);
  EXPECT_EQ(abs_r.dual, 0.0);
  yb(1) = std::nan("");
  computeResiduals(p, x, yA, yb, abs_r, rel_r, f);
  EXPECT_EQ(abs_r.primal, kInf);
  EXPECT_EQ(abs_r.dual, kInf);
  EXPECT_EQ(abs_r.gap, kInf);
  EXPECT_EQ(rel_r.gap, kInf);
  yb(1) = 0.0;
  yA(0) = kInf;
  computeResiduals(p, x, yA, yb, abs_r, rel_r, f);
  EXPECT_EQ(rel_r.dual, kInf);
}

// A backend that reports whatever it is told: the project's checks must catch it.
class ScriptedBackend final : public QpSolver {
 public:
  QpStatus status = QpStatus::Solved;
  Eigen::VectorXd x, y_A, y_bounds;
  bool certificate = false;
  std::string_view name() const override { return "scripted"; }
  std::string libraryVersion() const override { return "test"; }
  void reserve(Eigen::Index, Eigen::Index) override {}
  void resetWarmStart() override {}
  bool supportsWarmStart() const override { return false; }

 protected:
  void solveImpl(const QpProblem&, QpResult& r) override {
    r.status = status;
    r.x = x;
    r.y_A = y_A;
    r.y_bounds = y_bounds;
    r.has_certificate = certificate;
    r.message = "scripted";
  }
  const CommonOptions& common() const override { return options_; }
  CommonOptions options_;
};

TEST(ActiveSetRegression, NanMultiplierClaimedSolvedIsRejected) {
  QpProblem p(2, 0);
  p.H.setIdentity();
  p.lb << 1, -kInf;
  ScriptedBackend b;
  b.x = Eigen::Vector2d(1, 0);
  b.y_A = Eigen::VectorXd::Zero(0);
  b.y_bounds = Eigen::Vector2d(-1, std::nan(""));
  EXPECT_EQ(b.solve(p).status, QpStatus::NumericalFailure) << b.result().message;
  b.y_bounds = Eigen::Vector2d(-1, 0);  // the true KKT pair passes
  EXPECT_EQ(b.solve(p).status, QpStatus::Solved) << b.result().message;
}

// Bug 4: the primal residual is relative to each row's own bound, not to the largest bound.
TEST(ActiveSetRegression, PrimalResidualIsScaledRowByRow) {
  QpProblem p(3, 2);
  p.H.setIdentity();
  p.A << 1, 0, 0,  //
      0, 1, 0;
  p.lbA << -kInf, -1e8;  // an unrelated large bound
  p.ubA << 1.0, kInf;
  p.lb(2) = -1e19;       // a "large finite" bound used as infinity
  QpResiduals abs_r, rel_r;
  double f = 0.0;
  const Eigen::VectorXd yA = Eigen::VectorXd::Zero(2), yb = Eigen::VectorXd::Zero(3);
  computeResiduals(p, Eigen::Vector3d(1.04, 0.0, 0.0), yA, yb, abs_r, rel_r, f);
  EXPECT_NEAR(abs_r.primal, 0.04, 1e-12);
  EXPECT_NEAR(rel_r.primal, 0.04 / 1.04, 1e-12);  // own bound 1, roundoff scale |a x| = 1.04
  p.ubA(0) = 0.0;
  computeResiduals(p, Eigen::Vector3d(1.0, 0.0, 0.0), yA, yb, abs_r, rel_r, f);
  EXPECT_NEAR(rel_r.primal, 1.0, 1e-12);
  // And a backend claiming such a point as solved is refused.
  ScriptedBackend b;
  b.x = Eigen::Vector3d(1.0, 0.0, 0.0);
  b.y_A = yA;
  b.y_bounds = yb;
  p.g = -b.x;  // stationary at x with zero multipliers: only the primal check can fail
  EXPECT_EQ(b.solve(p).status, QpStatus::NumericalFailure);
}

// Bug 5: a (slightly or clearly) indefinite H is refused; a semidefinite one up to roundoff relative
// to the largest eigenvalue is accepted.
TEST(ActiveSetRegression, IndefiniteHessianIsRefusedRelativeToTheLargestEigenvalue) {
  QpProblem box(3, 0);
  box.H = -1e-8 * Eigen::MatrixXd::Identity(3, 3);
  box.g << 1, -1, 0.5;
  box.lb.setConstant(-1);
  box.ub.setConstant(1);
  ActiveSetSolver solver;
  const QpResult& r = solver.solve(box);
  EXPECT_EQ(r.status, QpStatus::InvalidInput) << r.message;
  EXPECT_NE(r.message.find("not positive semidefinite"), std::string::npos) << r.message;

  // Eigenvalues 10.8, 3, 1, 0 and -1.3e-5: semidefinite up to 1.2e-6 of the largest.
  std::mt19937 rng(13);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(testing::randomMatrix(rng, 5, 5)).householderQ();
  Eigen::VectorXd lambda(5);
  lambda << 10.8, 3.0, 1.0, 0.0, -1.3e-5;
  QpProblem p(5, 1);
  p.H = Q * lambda.asDiagonal() * Q.transpose();
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.g = testing::randomVector(rng, 5);
  p.A.row(0).setOnes();
  p.lbA << 0.5;
  p.ubA << 0.5;
  p.lb.setConstant(-1);
  p.ub.setConstant(1);
  const QpResult& rp = solver.solve(p);
  EXPECT_EQ(rp.status, QpStatus::Solved) << rp.message;
  EXPECT_TRUE(solver.usedProximal());
}

// Bug 5, second half: an Infeasible must carry a certificate that verifies; a wrong one is caught.
TEST(ActiveSetRegression, InfeasibleIsCertifiedAndAWrongCertificateIsCaught) {
  std::mt19937 rng(5);
  int certified = 0;
  for (int t = 0; t < 30; ++t) {
    testing::KnownQpSpec spec;
    spec.n = 5 + t % 15;
    spec.m_eq = 1 + t % 3;
    spec.m_ineq = 4;
    const QpProblem q = testing::makeContradictoryQp(rng, spec);
    ActiveSetSolver solver;
    const QpResult& r = solver.solve(q);
    ASSERT_EQ(r.status, QpStatus::Infeasible) << "case " << t << ": " << r.message;
    ASSERT_TRUE(r.has_certificate);
    double res = 0.0, support = 0.0;
    EXPECT_TRUE(verifyInfeasibilityCertificate(q, r.y_A, r.y_bounds, 1e-9, &res, &support));
    EXPECT_LT(support, 0.0);
    ++certified;
  }
  EXPECT_EQ(certified, 30);
  // A backend claiming infeasibility of a feasible problem with a made-up certificate.
  QpProblem p(2, 1);
  p.H.setIdentity();
  p.A << 1, 1;
  p.lbA << 0;
  p.ubA << 1;
  ScriptedBackend b;
  b.status = QpStatus::Infeasible;
  b.certificate = true;
  b.x = Eigen::Vector2d::Zero();
  b.y_A = Eigen::VectorXd::Ones(1);
  b.y_bounds = Eigen::Vector2d(-1, -1);  // A'y + y_b = 0 but support = 1 * 1 > 0
  EXPECT_EQ(b.solve(p).status, QpStatus::NumericalFailure) << b.result().message;
}

// The iteration limit grows with the problem: 1100 active bounds need > 1000 additions.
TEST(ActiveSetRegression, IterationLimitScalesWithTheProblem) {
  std::mt19937 rng(3);
  const int n = 1200;
  QpProblem p(n, 0);
  p.H.setIdentity();
  for (int j = 0; j < n; ++j) {  // 100 free variables, 1100 at a bound
    const double sign = testing::uniform(rng, -1.0, 1.0) < 0 ? -1.0 : 1.0;
    p.g(j) = j < 100 ? testing::uniform(rng, -0.9, 0.9) : sign * testing::uniform(rng, 1.2, 3.0);
  }
  p.lb.setConstant(-1);
  p.ub.setConstant(1);
  const Eigen::VectorXd x = (-p.g).cwiseMax(-1.0).cwiseMin(1.0);
  ActiveSetSolver solver;
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_GT(r.iterations, 1000);
  EXPECT_LE((r.x - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(r.summary.constraints_added, r.summary.active_constraints);
  ActiveSetSolver::Options fixed;
  fixed.max_iterations = 1000;
  ActiveSetSolver capped(fixed);
  EXPECT_EQ(capped.solve(p).status, QpStatus::IterationLimit);
}

TEST(ActiveSetRegression, TooLargeForTheDenseWorkspaceIsRefusedBeforeAllocating) {
  ActiveSetSolver::Options o;
  o.memory_limit_mb = 1.0;
  ActiveSetSolver solver(o);
  QpProblem p(200, 10);  // 6 * 200^2 * 8 bytes = 1.9 MB of workspace
  p.H.setIdentity();
  const QpResult& r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::InvalidInput);
  EXPECT_NE(r.message.find("too large for the dense active-set solver"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("n = 200"), std::string::npos) << r.message;
  EXPECT_GT(ActiveSetSolver::workspaceBytes(93261, 0), 4096.0 * 1024 * 1024);
}

TEST(ActiveSetRegression, SummarySaysWhichWarmStartRan) {
  std::mt19937 rng(8);
  testing::WholeBodySequence seq(rng, 32, 15, true);
  seq.target_scale = 3.0;
  ActiveSetSolver solver;
  const QpResult& r0 = solver.solve(seq.problem);
  ASSERT_EQ(r0.status, QpStatus::Solved);
  EXPECT_EQ(r0.summary.warm_start, "cold");
  EXPECT_EQ(r0.summary.stop_reason, "no violated constraint");
  ASSERT_GT(r0.summary.constraints_added, 0) << "the sequence should have active bounds";
  const QpResult& r1 = solver.solve(seq.problem);  // identical data: the factorization is reused
  EXPECT_EQ(r1.summary.warm_start, "factorization");
  EXPECT_EQ(r1.summary.constraints_added, 0);
  seq.step(1);  // H changed: the previous active set is re-added
  const QpResult& r2 = solver.solve(seq.problem);
  ASSERT_EQ(r2.status, QpStatus::Solved);
  EXPECT_EQ(r2.summary.warm_start, "active-set");
  solver.resetWarmStart();
  EXPECT_EQ(solver.solve(seq.problem).summary.warm_start, "cold");
  // The caller's promise that H and A are unchanged skips the comparisons and gives the same x.
  const Eigen::VectorXd x = solver.result().x;
  const QpResult& r3 = solver.solve(seq.problem, {DataChange::Unchanged, DataChange::Unchanged});
  EXPECT_EQ(r3.summary.warm_start, "factorization");
  EXPECT_LE((r3.x - x).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace telewalk::qp
