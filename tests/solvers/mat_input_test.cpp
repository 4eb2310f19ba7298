// Issue 13 for the .mat QP reader and the backends: NaN bounds and objective terms are errors, QPs
// too large for a dense solver are refused from the headers, truncated files say so, and an empty QP
// (n = 0) is solved by every backend without an abort. Files are written by the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <unistd.h>

#include "solvers/maros_meszaros.hpp"
#include "solvers/registry.hpp"

namespace telewalk::qp {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class MatInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("telewalk_mat_input_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A 2-variable QP with one general row and bounds on x0.
  static QpProblem problem() {
    QpProblem p;
    p.resize(2, 1);
    p.H << 2, 0, 0, 2;
    p.g << -1, -1;
    p.A << 1, 1;
    p.lbA << -1;
    p.ubA << 1;
    p.lb << -1, -kInfinity;
    p.ub << 1, kInfinity;
    return p;
  }
  std::string readError(const fs::path& file, const MatReadLimits& limits = {}) {
    try {
      readMarosMeszaros(file.string(), limits);
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(file.string(), 0), 0u) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error for " << file;
    return {};
  }
  fs::path dir_;
};

TEST_F(MatInputTest, NanBoundsOfBoundRowsAreErrors) {
  // lb(0) goes to the file as the l of an identity (bound) row: it used to be dropped silently.
  QpProblem p = problem();
  p.lb(0) = kNaN;
  writeMarosMeszaros((dir_ / "nan_l.mat").string(), p);
  EXPECT_NE(readError(dir_ / "nan_l.mat").find("field l: entry 2 is NaN"), std::string::npos);
  p = problem();
  p.ub(0) = kNaN;
  writeMarosMeszaros((dir_ / "nan_u.mat").string(), p);
  EXPECT_NE(readError(dir_ / "nan_u.mat").find("field u: entry 2 is NaN"), std::string::npos);
  p = problem();
  p.ubA(0) = kNaN;
  writeMarosMeszaros((dir_ / "nan_row.mat").string(), p);
  EXPECT_NE(readError(dir_ / "nan_row.mat").find("field u: entry 1 is NaN"), std::string::npos);
  p = problem();
  p.g(1) = kNaN;
  writeMarosMeszaros((dir_ / "nan_q.mat").string(), p);
  EXPECT_NE(readError(dir_ / "nan_q.mat").find("field q: entry 2 is not finite"), std::string::npos);
  writeMarosMeszaros((dir_ / "nan_r.mat").string(), problem(), kNaN);
  EXPECT_NE(readError(dir_ / "nan_r.mat").find("field r: expected a finite number"), std::string::npos);
  // Infinite bounds stay absent bounds.
  writeMarosMeszaros((dir_ / "good.mat").string(), problem());
  const MarosMeszarosProblem mm = readMarosMeszaros((dir_ / "good.mat").string());
  EXPECT_EQ(mm.problem.lb(0), -1.0);
  EXPECT_TRUE(std::isinf(mm.problem.lb(1)));
}

TEST_F(MatInputTest, TooLargeForADenseSolverIsRefusedWithTheNumbers) {
  writeMarosMeszaros((dir_ / "qp.mat").string(), problem());
  MatReadLimits limits;
  limits.max_dense_doubles = 7;  // n*n + m*n = 4 + 2*2 (one general and one bound row) = 8
  const std::string e = readError(dir_ / "qp.mat", limits);
  EXPECT_NE(e.find("too large for the dense solvers: n = 2, m = 2 need n*n + m*n = 8 doubles, more than the 7"),
            std::string::npos)
      << e;
  limits.max_dense_doubles = 3;  // P alone (2 x 2) is refused from its header, before matio reads it
  EXPECT_NE(readError(dir_ / "qp.mat", limits).find("is 2 x 2: a dense copy would need more than the 3 doubles"),
            std::string::npos);
  limits.max_dense_doubles = 8;
  EXPECT_NO_THROW(readMarosMeszaros((dir_ / "qp.mat").string(), limits));
  limits.max_file_bytes = 10;
  EXPECT_NE(readError(dir_ / "qp.mat", limits).find("bytes accepted for a .mat QP"), std::string::npos);
}

TEST_F(MatInputTest, TruncatedFoldersAndDevices) {
  writeMarosMeszaros((dir_ / "qp.mat").string(), problem());
  const auto size = fs::file_size(dir_ / "qp.mat");
  fs::copy_file(dir_ / "qp.mat", dir_ / "cut.mat");
  fs::resize_file(dir_ / "cut.mat", size * 2 / 3);
  const std::string e = readError(dir_ / "cut.mat");
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(readError(dir_).find("is a folder"), std::string::npos);
  EXPECT_NE(readError("/dev/zero").find("not a regular file"), std::string::npos);
}

TEST_F(MatInputTest, CorruptTagsAreRefusedBeforeMatioAllocatesThem) {
  // A dimensions tag declaring ~4 GB made matio ask for 8.5 GB (found by fuzz_mat_reader).
  writeMarosMeszaros((dir_ / "qp.mat").string(), problem());
  std::fstream f(dir_ / "qp.mat", std::ios::in | std::ios::out | std::ios::binary);
  std::uint32_t tag[2];
  f.seekg(152);  // header 128, variable tag 8, array flags 16: the dimensions tag
  f.read(reinterpret_cast<char*>(tag), 8);
  ASSERT_EQ(tag[0], 5u);  // miINT32
  ASSERT_EQ(tag[1], 8u);  // two dimensions
  tag[1] = 0xFF000000u;
  f.seekp(152);
  f.write(reinterpret_cast<const char*>(tag), 8);
  f.close();
  const std::string e = readError(dir_ / "qp.mat");
  EXPECT_NE(e.find("malformed variable at byte 128"), std::string::npos) << e;
}

TEST(EmptyQp, EveryBackendSolvesNZero) {
  QpProblem p;
  p.resize(0, 0);
  for (const std::string& name : registeredSolvers()) {
    SCOPED_TRACE(name);
    auto solver = makeSolver(name);
    const QpResult& r = solver->solve(p);  // Ceres aborted here ("parameter with size 0")
    EXPECT_EQ(r.status, QpStatus::Solved) << r.message;
    EXPECT_EQ(r.x.size(), 0);
  }
}

}  // namespace
}  // namespace telewalk::qp
