// QpRecorder: in-loop copies, files + index, exact read-back, and the recorded solution.
#include "solvers/qp_recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "qp_generators.hpp"
#include "solvers/maros_meszaros.hpp"
#include "solvers/registry.hpp"

namespace {

using namespace telewalk::qp;
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  return d;
}

// Bitwise as values (== on each entry; -0.0 == 0.0, infinities compare equal).
template <class M>
bool sameValues(const M& a, const M& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (!(a.data()[k] == b.data()[k])) return false;
  return true;
}

std::vector<telewalk::qp::testing::KnownQpSpec> specs() {
  telewalk::qp::testing::KnownQpSpec s;
  s.n = 12;
  s.m_eq = 4;
  s.m_ineq = 3;
  return {s};
}

TEST(QpRecording, RecordsWritesAndReadsBackExactly) {
  std::mt19937 rng(7);
  const int n = 12, m = 7;
  QpRecorder rec(3, n, m);
  std::vector<QpProblem> originals;
  std::vector<QpResult> results;
  auto solver = makeSolver("active-set");
  for (int k = 0; k < 3; ++k) {
    telewalk::qp::testing::KnownQp kq = telewalk::qp::testing::makeKnownQp(rng, specs()[0]);
    // Some infinite and some one-sided bounds, an exactly symmetric H.
    kq.problem.lb(0) = -std::numeric_limits<double>::infinity();
    kq.problem.ub(0) = std::numeric_limits<double>::infinity();
    kq.problem.ub(1) = std::numeric_limits<double>::infinity();
    kq.problem.H = (0.5 * (kq.problem.H + kq.problem.H.transpose())).eval();
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < i; ++j) kq.problem.H(i, j) = kq.problem.H(j, i);
    ASSERT_EQ(kq.problem.validate(), "");
    const QpResult& r = solver->solve(kq.problem);
    ASSERT_TRUE(r.isSolutionUsable()) << r.message;
    EXPECT_TRUE(rec.record(0.01 * k, kq.problem, r));
    originals.push_back(kq.problem);
    results.push_back(r);
  }
  EXPECT_FALSE(rec.record(1.0, originals[0], results[0]));  // full: counted, not stored
  EXPECT_EQ(rec.size(), 3u);
  EXPECT_EQ(rec.dropped(), 1u);
  QpProblem other(n + 1, m);
  QpRecorder rec2(2, n, m);
  EXPECT_FALSE(rec2.record(0, other, results[0]));  // wrong size
  EXPECT_EQ(rec2.dropped(), 1u);

  const fs::path dir = freshDir("telewalk_qp_recording_test");
  rec.write(dir.string(), "active-set");
  const auto files = listQpFiles(dir.string());
  ASSERT_EQ(files.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const RecordedQp q = readQpFile(files[k]);
    EXPECT_TRUE(sameValues(q.problem.H, originals[k].H));
    EXPECT_TRUE(sameValues(q.problem.g, originals[k].g));
    EXPECT_TRUE(sameValues(q.problem.A, originals[k].A));
    EXPECT_TRUE(sameValues(q.problem.lbA, originals[k].lbA));
    EXPECT_TRUE(sameValues(q.problem.ubA, originals[k].ubA));
    EXPECT_TRUE(sameValues(q.problem.lb, originals[k].lb));
    EXPECT_TRUE(sameValues(q.problem.ub, originals[k].ub));
    ASSERT_TRUE(q.has_solution);
    EXPECT_TRUE(sameValues(q.x, results[k].x));
    EXPECT_TRUE(sameValues(q.y_A, results[k].y_A));
    EXPECT_TRUE(sameValues(q.y_bounds, results[k].y_bounds));
    EXPECT_EQ(q.recorded_general_rows, m);
    EXPECT_EQ(q.seq, k);
    EXPECT_EQ(q.time_s, 0.01 * k);
    EXPECT_EQ(q.status, QpStatus::Solved);
    EXPECT_EQ(q.iterations, results[k].iterations);
    EXPECT_EQ(q.solve_time_s, results[k].solve_time_s);
    EXPECT_EQ(q.objective, results[k].objective);
  }
  // The index: header + one line per QP, in order.
  std::ifstream in(dir / "index.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "seq,time_s,file,status,iterations,solve_time_s,objective,n,m,solver");
  std::getline(in, line);
  EXPECT_EQ(line.rfind("0,0,qp_000000.mat,solved,", 0), 0u) << line;
  // Without the index, the folder is listed by name; plain Maros-Meszaros readers see the QP only.
  fs::remove(dir / "index.csv");
  EXPECT_EQ(listQpFiles(dir.string()), files);
  const MarosMeszarosProblem mm = readMarosMeszaros(files[1]);
  EXPECT_TRUE(sameValues(mm.problem.A, originals[1].A));
  fs::remove_all(dir);
}

// A general row with a single nonzero (the DCM MPC's row of a polygon edge parallel to an axis) comes
// back as that row, with its multiplier, not as a variable bound: the replay solves the recorded QP.
TEST(QpRecording, SingleNonzeroGeneralRowsStayRows) {
  QpProblem p(3, 2);
  p.H = Eigen::Matrix3d::Identity();
  p.g << -1, -2, -3;
  p.A << 0, 2, 0,   // x1 <= 0.5: one nonzero, active at the solution
      1, 1, 1;
  p.lbA << -kInfinity, -kInfinity;
  p.ubA << 1.0, 10.0;
  p.lb = Eigen::Vector3d::Constant(-5);
  p.ub = Eigen::Vector3d::Constant(5);
  auto solver = makeSolver("active-set");
  const QpResult r = solver->solve(p);
  ASSERT_EQ(r.status, QpStatus::Solved);
  ASSERT_NEAR(r.x(1), 0.5, 1e-12);
  QpRecorder rec(1, 3, 2);
  ASSERT_TRUE(rec.record(0, p, r));
  const fs::path dir = freshDir("telewalk_qp_recording_single");
  rec.write(dir.string(), "active-set");
  const RecordedQp q = readQpFile(listQpFiles(dir.string()).at(0));
  ASSERT_EQ(q.problem.numConstraints(), 2);
  EXPECT_TRUE(sameValues(q.problem.A, p.A));
  EXPECT_TRUE(sameValues(q.problem.ubA, p.ubA));
  EXPECT_TRUE(sameValues(q.problem.ub, p.ub));
  ASSERT_TRUE(q.has_solution);
  EXPECT_TRUE(sameValues(q.y_A, r.y_A));
  EXPECT_GT(std::abs(q.y_A(0)), 0.1);
  // A plain reader still turns the row into a bound, and a bad m_general is refused.
  EXPECT_EQ(readMarosMeszaros(listQpFiles(dir.string()).at(0)).problem.numConstraints(), 1);
  EXPECT_THROW(readMarosMeszaros(listQpFiles(dir.string()).at(0), {}, 99), std::runtime_error);
  fs::remove_all(dir);
}

TEST(QpRecording, PlainMarosMeszarosFileHasNoSolution) {
  std::mt19937 rng(3);
  const auto kq = telewalk::qp::testing::makeKnownQp(rng, specs()[0]);
  const fs::path dir = freshDir("telewalk_qp_recording_plain");
  fs::create_directories(dir);
  QpProblem p = kq.problem;
  for (Eigen::Index i = 0; i < p.H.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) p.H(i, j) = p.H(j, i);
  writeMarosMeszaros((dir / "a.mat").string(), p);
  const RecordedQp q = readQpFile((dir / "a.mat").string());
  EXPECT_FALSE(q.has_solution);
  EXPECT_EQ(q.recorded_general_rows, -1);
  EXPECT_TRUE(sameValues(q.problem.A, p.A));
  EXPECT_THROW(listQpFiles((dir / "none").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
