// The standard test set: every Maros-Meszaros problem with n <= 200 (../shared/qp/maros-meszaros-small,
// reference objectives from two independent solvers) solved by the active-set solver to a relative
// 1e-6 in the objective (r included), with the project's residuals within the tolerances; and
// generated problems up to n = 1500 with references built from their KKT conditions.
#include "solvers/active_set_solver.hpp"
#include "solvers/maros_meszaros.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace telewalk::qp {
namespace {

namespace fs = std::filesystem;

fs::path dataDir() {
  if (const char* env = std::getenv("TELEWALK_QP_DATA")) return env;
  return TELEWALK_QP_DATA_DIR;
}

struct Reference {
  std::string name;
  int n = 0;
  double objective = 0.0;
};

std::vector<Reference> readReferences(const fs::path& csv) {
  std::vector<Reference> refs;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header: name,n,m_general,objective
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string name, n, m, f;
    std::getline(ss, name, ',');
    std::getline(ss, n, ',');
    std::getline(ss, m, ',');
    std::getline(ss, f, ',');
    refs.push_back({name, std::stoi(n), std::stod(f)});
  }
  return refs;
}

TEST(MarosMeszarosSuite, EverySmallProblemMatchesItsReference) {
  const fs::path dir = dataDir();
  ASSERT_TRUE(fs::exists(dir / "reference.csv"))
      << dir << " is missing: the suite needs ../shared/qp/maros-meszaros-small (or TELEWALK_QP_DATA)";
  const auto refs = readReferences(dir / "reference.csv");
  ASSERT_EQ(refs.size(), 35u);
  int right = 0;
  for (const Reference& ref : refs) {
    SCOPED_TRACE(ref.name);
    const MarosMeszarosProblem mm = readMarosMeszaros((dir / (ref.name + ".mat")).string());
    ASSERT_EQ(mm.problem.numVariables(), ref.n);
    ActiveSetSolver solver;  // default options: tolerances 1e-9 relative
    const QpResult& r = solver.solve(mm.problem);
    EXPECT_EQ(r.status, QpStatus::Solved) << r.message;
    const double f = r.objective + mm.r;
    const double err = std::abs(f - ref.objective) / std::max(1.0, std::abs(ref.objective));
    EXPECT_LE(err, 1e-6) << "objective " << f << " vs " << ref.objective;
    EXPECT_LE(r.relative_residuals.primal, 1e-9);
    EXPECT_LE(r.relative_residuals.dual, 1e-9);
    EXPECT_LE(r.relative_residuals.gap, 1e-9);
    if (r.status == QpStatus::Solved && err <= 1e-6) ++right;
  }
  EXPECT_EQ(right, 35);
}

// The class of problems a dense solver should handle, with references from their KKT construction.
struct Family {
  const char* name;
  testing::KnownQpSpec spec;
};

void expectKnown(const testing::KnownQp& k, double tol) {
  ActiveSetSolver solver;
  const QpResult& r = solver.solve(k.problem);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_LE(std::abs(r.objective - k.objective) / std::max(1.0, std::abs(k.objective)), tol)
      << r.objective << " vs " << k.objective;
  EXPECT_LE(r.relative_residuals.primal, 1e-9);
  EXPECT_LE(r.relative_residuals.dual, 1e-9);
  EXPECT_LE(r.relative_residuals.gap, 1e-9);
}

TEST(GeneratedSuite, DenseFamiliesUpTo1500Variables) {
  std::mt19937 rng(1500);
  auto spec = [](int n, int m_eq, int m_ineq, int psd_rank, int duplicates, double active) {
    testing::KnownQpSpec s;
    s.n = n;
    s.m_eq = m_eq;
    s.m_ineq = m_ineq;
    s.psd_rank = psd_rank;
    s.duplicate_rows = duplicates;
    s.active_fraction = active;
    s.bounded_fraction = 1.0;
    return s;
  };
  const Family families[] = {
      {"random dense n=400", spec(400, 20, 200, -1, 0, 0.4)},
      {"degenerate (duplicated active rows) n=300", spec(300, 10, 150, -1, 30, 0.6)},
      {"PSD with a 150-dimensional nullspace n=300", spec(300, 10, 100, 150, 0, 0.5)},
      {"LP-like (H = 0) n=200", spec(200, 20, 180, 0, 0, 0.9)},
      {"redundant equalities n=300", spec(300, 40, 50, -1, 20, 0.3)},
      {"random dense n=1500", spec(1500, 30, 300, -1, 0, 0.3)},
  };
  for (const Family& f : families) {
    SCOPED_TRACE(f.name);
    expectKnown(testing::makeKnownQp(rng, f.spec), 1e-6);
  }
}

TEST(GeneratedSuite, FarkasInfeasibleIsCertified) {
  std::mt19937 rng(99);
  for (int n : {50, 300}) {
    SCOPED_TRACE(n);
    testing::KnownQpSpec s;
    s.n = n;
    s.m_eq = 5;
    s.m_ineq = n / 2;
    const auto k = testing::makeKnownQp(rng, s);
    // Three rows whose nonnegative combination is 0 with a positive right-hand side:
    // a'x >= 1, b'x >= 1, -(a + b)'x >= 0.
    const Eigen::VectorXd a = testing::randomVector(rng, n), b = testing::randomVector(rng, n);
    Eigen::MatrixXd rows(3, n);
    rows << a.transpose(), b.transpose(), -(a + b).transpose();
    const QpProblem q = testing::withRows(k.problem, rows, Eigen::Vector3d(1.0, 1.0, 0.0),
                                          Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
    ActiveSetSolver solver;
    const QpResult& r = solver.solve(q);
    ASSERT_EQ(r.status, QpStatus::Infeasible) << r.message;
    EXPECT_TRUE(r.has_certificate);
    EXPECT_TRUE(verifyInfeasibilityCertificate(q, r.y_A, r.y_bounds, 1e-9, nullptr, nullptr));
  }
}

}  // namespace
}  // namespace telewalk::qp
