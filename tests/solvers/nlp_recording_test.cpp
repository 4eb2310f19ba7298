// Recorded NLPs (family + parameters + initial guess): round trip, the checks on read, replay; and
// the SQP's QP subproblems written as a qp::QpRecorder folder.
#include "solvers/nlp/nlp_recording.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"
#include "solvers/nlp/sqp_solver.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace telewalk::nlp {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("telewalk_nlp_" + name);
  fs::remove_all(dir);
  return dir;
}

NlpRecord unicycleRecord() {
  UnicycleMpcParameters p;
  p.knots = 5;
  p.initial[2] = 0.1 / 3.0;  // a number that needs all 17 digits
  NlpRecord r;
  r.family = "unicycle_mpc";
  r.parameters = p.toVector();
  r.x0 = Eigen::VectorXd::LinSpaced(5 * p.knots + 3, -1.0 / 7.0, 2.0 / 3.0);
  r.y_g0 = Eigen::VectorXd::Constant(3 * p.knots + 3, std::sqrt(2.0));
  r.seq = 42;
  r.time_s = 1.0 / 3.0;
  return r;
}

TEST(NlpRecording, RoundTripIsBitExact) {
  const fs::path dir = freshDir("roundtrip");
  const NlpRecord r = unicycleRecord();
  const std::string path = writeNlpRecord(dir.string(), r);
  EXPECT_EQ(fs::path(path).filename(), "nlp_000042.nlp");
  const NlpRecord back = readNlpRecord(path);
  EXPECT_EQ(back.family, r.family);
  EXPECT_EQ(back.parameters, r.parameters);
  EXPECT_EQ(back.x0, r.x0);
  EXPECT_EQ(back.y_g0, r.y_g0);
  EXPECT_EQ(back.y_x0.size(), 0);
  EXPECT_EQ(back.seq, 42);
  EXPECT_EQ(back.time_s, r.time_s);
  EXPECT_EQ(listNlpRecords(dir.string()), std::vector<std::string>{path});
}

TEST(NlpRecording, ReplayedRecordsSolveToTheSameOptimum) {
  const fs::path dir = freshDir("replay");
  NlpRecord r;
  r.family = "hs071";
  r.x0 = (Eigen::VectorXd(4) << 1, 5, 5, 1).finished();
  const NlpRecord back = readNlpRecord(writeNlpRecord(dir.string(), r));
  auto problem = makeRecordedProblem(back);
  for (const std::string& name : registeredNlpSolvers()) {
    auto solver = makeNlpSolver(name);
    const NlpResult& result = solver->solve(*problem, back.x0);
    EXPECT_EQ(result.status, NlpStatus::Solved) << name;
    EXPECT_NEAR(result.objective, 17.0140171451, 1e-6 * 17.0) << name;
  }
}

// Writes `text` as a record file and returns readNlpRecord's error.
std::string readError(const std::string& text) {
  const fs::path dir = freshDir("bad");
  fs::create_directories(dir);
  const std::string path = (dir / "nlp_000000.nlp").string();
  std::ofstream(path) << text;
  try {
    makeRecordedProblem(readNlpRecord(path));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(NlpRecording, RefusesMalformedFilesNamingFileAndLine) {
  const std::string good =
      "telewalk-nlp-record 1\nfamily hs035\nseq 0\ntime_s 0\nparameters 0\nx0 3\n0.5 0.5 0.5\ny_g0 0\ny_x0 0\nend\n";
  EXPECT_EQ(readError(good), "");
  EXPECT_THAT(readError("telewalk-qp-record 1\n"), HasSubstr(":1: expected \"telewalk-nlp-record\""));
  EXPECT_THAT(readError("telewalk-nlp-record 2\nfamily hs035\n"), HasSubstr("version 2 (this reader knows version 1)"));
  std::string nan = good;
  nan.replace(nan.find("0.5 0.5 0.5"), 11, "0.5 nan 0.5");
  EXPECT_THAT(readError(nan), HasSubstr(":7: x0: expected a finite number, got \"nan\""));
  EXPECT_THAT(readError(good.substr(0, good.size() - 20)), HasSubstr("unexpected end of file"));
  EXPECT_THAT(readError(good + "more\n"), HasSubstr(":11: text after \"end\""));
  std::string short_x = good;
  short_x.replace(short_x.find("x0 3\n0.5 0.5 0.5"), 16, "x0 2\n0.5 0.5");
  EXPECT_THAT(readError(short_x), HasSubstr("x0 has 2 entries, the hs035 problem 3"));
  std::string family = good;
  family.replace(family.find("hs035"), 5, "hs999");
  EXPECT_THAT(readError(family), HasSubstr("unknown NLP problem family \"hs999\""));
  std::string huge = good;
  huge.replace(huge.find("x0 3"), 4, "x0 99999999999");
  EXPECT_THAT(readError(huge), HasSubstr("x0: expected a count in [0, 10000000]"));
}

TEST(NlpRecording, RefusesToWriteNonFiniteNumbers) {
  NlpRecord r = unicycleRecord();
  r.x0(3) = std::nan("");
  EXPECT_THROW(writeNlpRecord(freshDir("nan").string(), r), std::invalid_argument);
  r = unicycleRecord();
  r.family = "two words";
  EXPECT_THROW(writeNlpRecord(freshDir("name").string(), r), std::invalid_argument);
}

TEST(SqpSolver, RecordsItsQpSubproblemsForBenchSolvers) {
  UnicycleMpcParameters p;
  p.knots = 8;
  UnicycleMpcProblem problem(p);
  SqpSolver::Options o;
  o.record_qp_capacity = 100;
  SqpSolver sqp(o);
  const NlpResult& r = sqp.solve(problem, Eigen::VectorXd::Zero(5 * p.knots + 3));
  ASSERT_EQ(r.status, NlpStatus::Solved);
  const fs::path dir = freshDir("qps");
  const std::size_t written = sqp.writeRecordedQps(dir.string());
  EXPECT_GE(written, static_cast<std::size_t>(r.iterations));  // one per step, more with corrections
  const std::vector<std::string> files = qp::listQpFiles(dir.string());
  ASSERT_EQ(files.size(), written);
  // Each file replays to the step the SQP took from it (the active set solves it again alike).
  auto active_set = qp::makeSolver("active-set");
  for (const std::string& file : files) {
    const qp::RecordedQp q = qp::readQpFile(file);
    ASSERT_TRUE(q.has_solution);
    EXPECT_EQ(q.recorded_general_rows, 3 * p.knots + 3);
    EXPECT_EQ(q.problem.numConstraints(), 3 * p.knots + 3) << "single-nonzero rows stay rows";
    active_set->resetWarmStart();
    const qp::QpResult& again = active_set->solve(q.problem);
    ASSERT_EQ(again.status, qp::QpStatus::Solved) << file;
    EXPECT_LT((again.x - q.x).lpNorm<Eigen::Infinity>(), 1e-8) << file;
  }
}

}  // namespace
}  // namespace telewalk::nlp
