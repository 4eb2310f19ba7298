// Maros-Meszaros .mat IO: exact write/read round trip, files written by scipy.io.savemat, errors.
#include "solvers/active_set_solver.hpp"
#include "solvers/maros_meszaros.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace telewalk::qp {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("telewalk_mm_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(MarosMeszaros, WriteReadRoundTripIsExact) {
  std::mt19937 rng(17);
  testing::KnownQpSpec spec;
  spec.n = 12;
  spec.m_eq = 3;
  spec.m_ineq = 7;
  spec.bounded_fraction = 0.6;
  const auto k = testing::makeKnownQp(rng, spec);
  const fs::path file = tempDir() / "roundtrip.mat";
  writeMarosMeszaros(file.string(), k.problem, 1.25);
  const MarosMeszarosProblem back = readMarosMeszaros(file.string());
  const QpProblem& p = back.problem;
  EXPECT_EQ(back.r, 1.25);
  ASSERT_EQ(p.numVariables(), k.problem.numVariables());
  ASSERT_EQ(p.numConstraints(), k.problem.numConstraints());
  EXPECT_TRUE(p.H == k.problem.H);
  EXPECT_TRUE(p.g == k.problem.g);
  EXPECT_TRUE(p.A == k.problem.A);
  EXPECT_TRUE(p.lbA == k.problem.lbA);
  EXPECT_TRUE(p.ubA == k.problem.ubA);
  EXPECT_TRUE(p.lb == k.problem.lb);
  EXPECT_TRUE(p.ub == k.problem.ub);
  EXPECT_GT(back.bound_rows, 0);
  // And it still solves to the known solution.
  ActiveSetSolver solver;
  const auto& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::Solved);
  EXPECT_LE((r.x - k.x).cwiseAbs().maxCoeff(), 1e-9);
  fs::remove(file);
}

TEST(MarosMeszaros, ErrorsAreClear) {
  const fs::path dir = tempDir();
  try {
    readMarosMeszaros((dir / "missing.mat").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mat: cannot open"), std::string::npos) << e.what();
  }
  const fs::path junk = dir / "junk.mat";
  std::ofstream(junk) << "this is not a mat file at all, just some text that is long enough to hold a header"
                         "...................................................................................";
  EXPECT_THROW(readMarosMeszaros(junk.string()), std::runtime_error);
  fs::remove(junk);
}

bool haveScipy() {
  return std::system("/usr/bin/python3 -c 'import scipy.io, scipy.sparse' > /dev/null 2>&1") == 0;
}

// scipy.io.savemat: 1-D arrays stored as 1 x n, sparse P, upper-triangular P, dense P, missing r,
// identity rows of A, +-1e20 infinities.
TEST(MarosMeszaros, ReadsFilesWrittenByScipy) {
  ASSERT_TRUE(haveScipy()) << "/usr/bin/python3 with scipy (python3-scipy, installed by setup.sh) is needed";
  const fs::path dir = tempDir();
  const fs::path script = dir / "write.py";
  std::ofstream(script) << R"(
import sys
import numpy as np
import scipy.io, scipy.sparse as sp
out = sys.argv[1]
P = np.array([[4.0, 1.0, 0.0], [1.0, 2.0, 0.5], [0.0, 0.5, 3.0]])
q = np.array([1.0, -2.0, 0.5])
A = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
l = np.array([1.0, -1e20, -1.0, -1e20])
u = np.array([1.0, 0.5, 1.0, 4.0])
scipy.io.savemat(out + "/full_sparse.mat", {"P": sp.csc_matrix(P), "q": q, "r": 3.0, "A": sp.csc_matrix(A), "l": l, "u": u})
scipy.io.savemat(out + "/upper.mat", {"P": sp.csc_matrix(np.triu(P)), "q": q, "r": 3.0, "A": sp.csc_matrix(A), "l": l, "u": u})
scipy.io.savemat(out + "/dense.mat", {"P": P, "q": q.reshape(-1, 1), "A": A, "l": l, "u": u})
scipy.io.savemat(out + "/bad_size.mat", {"P": P, "q": np.array([1.0, 2.0]), "A": A, "l": l, "u": u})
scipy.io.savemat(out + "/no_A.mat", {"P": P, "q": q})
)";
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + dir.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* name : {"full_sparse.mat", "upper.mat", "dense.mat"}) {
    SCOPED_TRACE(name);
    const MarosMeszarosProblem mm = readMarosMeszaros((dir / name).string());
    const QpProblem& p = mm.problem;
    ASSERT_EQ(p.numVariables(), 3);
    EXPECT_EQ(p.validate(), "");
    EXPECT_DOUBLE_EQ(p.H(0, 1), 1.0);
    EXPECT_DOUBLE_EQ(p.H(1, 0), 1.0);
    EXPECT_DOUBLE_EQ(p.H(2, 1), 0.5);
    EXPECT_DOUBLE_EQ(p.H(0, 0), 4.0);
    EXPECT_DOUBLE_EQ(p.g(1), -2.0);
    EXPECT_EQ(mm.r, std::string(name) == "dense.mat" ? 0.0 : 3.0);
    // Rows 2 (identity on x0) and 3 (2 x2 <= 4) became bounds; rows 0 and 1 stay general.
    EXPECT_EQ(mm.bound_rows, 2);
    ASSERT_EQ(p.numConstraints(), 2);
    EXPECT_EQ(p.lbA(0), 1.0);
    EXPECT_TRUE(std::isinf(p.lbA(1)) && p.lbA(1) < 0);
    EXPECT_EQ(p.lb(0), -1.0);
    EXPECT_EQ(p.ub(0), 1.0);
    EXPECT_EQ(p.ub(2), 2.0);
    EXPECT_TRUE(std::isinf(p.lb(2)));
    ActiveSetSolver solver;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Solved) << solver.result().message;
  }
  try {
    readMarosMeszaros((dir / "bad_size.mat").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field q: expected a vector of 3 entries, got 1 x 2"), std::string::npos) << e.what();
  }
  try {
    readMarosMeszaros((dir / "no_A.mat").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field A is missing"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace telewalk::qp
