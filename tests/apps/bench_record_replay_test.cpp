// telewalk walk --record-qp on the short walk: every whole-body QP is written, reads back exactly,
// and the active-set solver reproduces the recorded solutions (cold, and warm in sequence).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"
#include "io/json_reader.hpp"
#include "solvers/qp_recording.hpp"
#include "solvers/registry.hpp"

namespace {

using namespace telewalk;
namespace fs = std::filesystem;

const fs::path& recordedDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("telewalk_bench_record_replay_" + std::to_string(::getpid()) + "");
    fs::remove_all(d);
    const auto r = telewalk::testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --record-qp " +
                                        d.string() + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"qp_recorded\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"qp_record_dropped\":0"), std::string::npos) << r.out;
    return d;
  }();
  return dir;
}

template <class M>
bool sameValues(const M& a, const M& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k)
    if (!(a.data()[k] == b.data()[k])) return false;
  return true;
}

// The KKT conditions of a recorded solution, computed here with plain Eigen (not through the
// project's residual routine, which the solver wrapper itself uses): feasibility of rows and bounds,
// stationarity H x + g + A' y_A + y_bounds = 0, and each multiplier's sign on its active side (the
// convention of solvers/qp_problem.hpp). Returns the largest violation, relative to the data's scale.
double kktViolation(const qp::QpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& y_A,
                    const Eigen::VectorXd& y_b) {
  const double scale = std::max({1.0, p.H.cwiseAbs().maxCoeff(), p.g.lpNorm<Eigen::Infinity>(),
                                 p.A.size() ? p.A.cwiseAbs().maxCoeff() : 0.0});
  double worst = ((p.H * x + p.g + p.A.transpose() * y_A + y_b).lpNorm<Eigen::Infinity>()) / scale;
  const Eigen::VectorXd Ax = p.A * x;
  auto side = [&](double value, double lo, double hi, double y) {
    double v = std::max({0.0, lo - value, value - hi});
    const double tol = 1e-7 * std::max(1.0, std::abs(value));
    if (y > 1e-9 && !(std::abs(value - hi) <= tol)) v = std::max(v, y);     // y > 0 only at an upper bound
    if (y < -1e-9 && !(std::abs(value - lo) <= tol)) v = std::max(v, -y);   // y < 0 only at a lower bound
    return v;
  };
  for (Eigen::Index i = 0; i < Ax.size(); ++i) worst = std::max(worst, side(Ax(i), p.lbA(i), p.ubA(i), y_A(i)));
  for (Eigen::Index j = 0; j < x.size(); ++j) worst = std::max(worst, side(x(j), p.lb(j), p.ub(j), y_b(j)));
  return worst;
}

void everyCycleIsRecordedWithAnIndex() {
  const auto files = qp::listQpFiles(recordedDir().string());
  ASSERT_GT(files.size(), 300u);  // the short walk is ~800 cycles
  std::ifstream in(recordedDir() / "index.csv");
  std::string line;
  std::size_t lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, files.size() + 1);
  for (std::size_t k = 0; k < files.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "qp_%06zu.mat", k);
    EXPECT_EQ(fs::path(files[k]).filename().string(), name);
  }
}

void filesRoundTripExactlyAndResolveToTheRecordedSolution() {
  const auto files = qp::listQpFiles(recordedDir().string());
  ASSERT_GT(files.size(), 300u);
  auto cold = qp::makeSolver("active-set");
  auto ipopt = qp::makeSolver("ipopt");
  const fs::path again = fs::temp_directory_path() / ("telewalk_bench_record_again_" + std::to_string(::getpid()) + "");
  fs::remove_all(again);
  for (const std::size_t k : {std::size_t{0}, std::size_t{1}, files.size() / 3, files.size() / 2, files.size() - 1}) {
    const qp::RecordedQp q = qp::readQpFile(files[k]);
    SCOPED_TRACE(files[k]);
    ASSERT_EQ(q.problem.validate(), "");
    // The whole-body QP with the base eliminated: 26 joint velocities, CoM 3 + right foot 6 rows.
    EXPECT_EQ(q.problem.numVariables(), 26);
    EXPECT_EQ(q.problem.numConstraints(), 9);  // no general row came back as a bound
    EXPECT_EQ(q.recorded_general_rows, 9);
    EXPECT_TRUE(sameValues(q.problem.H, Eigen::MatrixXd(q.problem.H.transpose())));  // exactly symmetric: read as is
    ASSERT_TRUE(q.has_solution);
    EXPECT_EQ(q.status, qp::QpStatus::Solved);
    EXPECT_EQ(q.seq, static_cast<long>(k));
    // Written again and read again: the same numbers, bit for bit.
    qp::QpResult r;
    r.x = q.x;
    r.y_A = q.y_A;
    r.y_bounds = q.y_bounds;
    r.status = q.status;
    qp::QpRecorder rec(1, q.problem.numVariables(), q.problem.numConstraints());
    ASSERT_TRUE(rec.record(q.time_s, q.problem, r));
    rec.write(again.string(), "active-set");
    const qp::RecordedQp b = qp::readQpFile((again / "qp_000000.mat").string());
    EXPECT_TRUE(sameValues(b.problem.H, q.problem.H));
    EXPECT_TRUE(sameValues(b.problem.g, q.problem.g));
    EXPECT_TRUE(sameValues(b.problem.A, q.problem.A));
    EXPECT_TRUE(sameValues(b.problem.lbA, q.problem.lbA));
    EXPECT_TRUE(sameValues(b.problem.ubA, q.problem.ubA));
    EXPECT_TRUE(sameValues(b.problem.lb, q.problem.lb));
    EXPECT_TRUE(sameValues(b.problem.ub, q.problem.ub));
    EXPECT_TRUE(sameValues(b.x, q.x));
    // The recorded solution satisfies the KKT conditions checked here, and an interior-point backend
    // (another algorithm, another library) finds the same point: the recording is right, not only
    // reproducible by the solver that wrote it.
    EXPECT_LE(kktViolation(q.problem, q.x, q.y_A, q.y_bounds), 1e-8);
    const qp::QpResult& ip = ipopt->solve(q.problem);
    ASSERT_TRUE(ip.isSolutionUsable()) << ip.message;
    EXPECT_LE((ip.x - q.x).lpNorm<Eigen::Infinity>(), 1e-6);
    // A cold re-solve gives the recorded solution (strictly convex: unique).
    cold->resetWarmStart();
    const qp::QpResult& c = cold->solve(q.problem);
    ASSERT_TRUE(c.isSolutionUsable()) << c.message;
    EXPECT_LE((c.x - q.x).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LE(std::abs(c.objective - q.objective), 1e-9 * std::max(1.0, std::abs(q.objective)));
  }
  fs::remove_all(again);
}

void warmReplayInSequenceReproducesTheRun() {
  const auto files = qp::listQpFiles(recordedDir().string());
  ASSERT_GT(files.size(), 300u);
  auto warm = qp::makeSolver("active-set");
  double worst = 0;
  for (const auto& f : files) {
    const qp::RecordedQp q = qp::readQpFile(f);
    const qp::QpResult& r = warm->solve(q.problem);
    ASSERT_TRUE(r.isSolutionUsable()) << f << ": " << r.message;
    ASSERT_TRUE(q.has_solution);
    worst = std::max(worst, (r.x - q.x).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LE(worst, 1e-9);
}

void benchSolversReplaysTheRecording() {
  const fs::path report = fs::temp_directory_path() / ("telewalk_bench_report_" + std::to_string(::getpid()) + "");
  fs::remove_all(report);
  // Every backend, a prefix of the recording (the reference backends take ms per solve).
  auto r = telewalk::testing::runTelewalk("bench solvers --problems " + recordedDir().string() + " --limit 40 --json --report " +
                                          report.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  for (const char* name : {"active-set", "ipopt", "nlopt-slsqp", "ceres"}) {
    EXPECT_NE(r.out.find(std::string("\"solver\":\"") + name + "\",\"mode\":\"cold\""), std::string::npos) << name;
    EXPECT_NE(r.out.find(std::string("\"solver\":\"") + name + "\",\"mode\":\"warm\""), std::string::npos) << name;
  }
  EXPECT_NE(r.out.find("\"problems\":40"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"solver\":\"active-set\",\"mode\":\"cold\",\"solved\":40,\"success_rate\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("active-set warm done"), std::string::npos) << r.err;  // progress on stderr
  const std::string md = telewalk::testing::readAll(report / "report.md");
  // The report's rows: the normalised shifted geometric mean first, the fastest backend of a mode at 1.0.
  EXPECT_NE(md.find("| active-set | warm | 1.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("40/40 (100.0 %)"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(report / "solve_times.csv"));
  // Text output, and any folder of Maros-Meszaros files (no index: sorted by name).
  const fs::path plain = fs::temp_directory_path() / ("telewalk_bench_plain_" + std::to_string(::getpid()) + "");
  fs::remove_all(plain);
  fs::create_directories(plain);
  for (const char* f : {"qp_000010.mat", "qp_000011.mat", "qp_000012.mat"}) fs::copy_file(recordedDir() / f, plain / f);
  r = telewalk::testing::runTelewalk("bench solvers --problems " + plain.string() + " --solvers active-set,nlopt-slsqp");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 problems"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nlopt-slsqp"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("ipopt"), std::string::npos) << r.out;
  // Bad input: exit 2 with the reason.
  r = telewalk::testing::runTelewalk("bench solvers --problems " + plain.string() + " --solvers no-such-solver");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-solver"), std::string::npos) << r.err;
  r = telewalk::testing::runTelewalk("bench solvers --problems " + (plain / "missing").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  fs::remove_all(plain);
  fs::remove_all(report);
}

// --repeat R: R solver objects in lockstep, the fastest time of each problem kept. Their solves of a
// problem start from the same state, so they agree; per problem the fastest of R is at most the first
// solve, so every percentile is at most the single-shot one.
void benchSolversRepeatsEachSolveFromTheSameState() {
  auto r = telewalk::testing::runTelewalk("bench solvers --problems " + recordedDir().string() +
                                          " --solvers active-set --limit 200 --repeat 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = telewalk::io::FlatJson::parse(r.out);
  EXPECT_EQ(j.number("repeat", 0), 3);
  EXPECT_GT(j.number("machine_interruptions.measured_s", 0), 0.4);
  EXPECT_GE(j.number("machine_interruptions.per_s", -1), 0);
  ASSERT_EQ(j.arraySize("sets[0].results"), 2);
  for (int k = 0; k < 2; ++k) {
    const std::string p = "sets[0].results[" + std::to_string(k) + "].";
    SCOPED_TRACE(j.string(p + "mode"));
    EXPECT_EQ(j.number(p + "solved", 0), 200);
    EXPECT_EQ(j.number(p + "repeat_mismatches", -1), 0);
    const double p50 = j.number(p + "solve_time_us.p50", 1e9), p99 = j.number(p + "solve_time_us.p99", 1e9);
    EXPECT_GT(p50, 0);
    EXPECT_LE(p50, j.number(p + "single_shot_time_us.p50", 0));
    EXPECT_LE(p99, j.number(p + "single_shot_time_us.p99", 0));
  }
  r = telewalk::testing::runTelewalk("bench solvers --problems " + recordedDir().string() + " --repeat 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--repeat"), std::string::npos) << r.err;
}

// walk --record-qp with the DCM MPC in the loop: its QPs go to DIR/mpc/ beside the whole-body ones,
// in the same format, and bench solvers replays both streams, with and without the recorded
// active-set hints. (Measured 2026-12-21: in the short walk no inequality row of the MPC is active in
// any of its ~830 QPs; the ZMP stays inside its box. The MPC of issue 26 is where that changes.)
void mpcStreamIsRecordedBesideTheWholeBodyOne() {
  std::string t = telewalk::testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  auto replace = [&t](const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
  };
  replace("\"../models/icub/robot.toml\"", "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  replace("type = \"instantaneous\"", "type = \"mpc\"");
  const fs::path dir = fs::temp_directory_path() / ("telewalk_record_mpc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "walk_mpc.toml") << t;
  auto r = telewalk::testing::runTelewalk("walk --config " + (dir / "walk_mpc.toml").string() + " --record-qp " +
                                          (dir / "rec").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto walk = telewalk::io::FlatJson::parse(r.out);
  const auto wb = qp::listQpFiles((dir / "rec").string());
  const auto mpc = qp::listQpFiles((dir / "rec" / "mpc").string());
  // One MPC QP per cycle (the MPC runs every cycle of the short walk: 823 cycles measured 2026-12-21).
  EXPECT_EQ(static_cast<double>(mpc.size()), walk.number("mpc_qp_solves", -1));
  EXPECT_EQ(wb.size(), mpc.size());
  ASSERT_GT(mpc.size(), 300u);
  auto cold = qp::makeSolver("active-set");
  auto ipopt = qp::makeSolver("ipopt");
  for (const std::size_t k : {std::size_t{0}, mpc.size() / 4, mpc.size() / 2, 3 * mpc.size() / 4, mpc.size() - 1}) {
    const qp::RecordedQp q = qp::readQpFile(mpc[k]);
    SCOPED_TRACE(mpc[k]);
    ASSERT_EQ(q.problem.validate(), "");
    EXPECT_NE(q.problem.numVariables(), 26);  // not a whole-body QP written to the wrong folder
    ASSERT_TRUE(q.has_solution);
    EXPECT_LE(kktViolation(q.problem, q.x, q.y_A, q.y_bounds), 1e-8);
    cold->resetWarmStart();
    const qp::QpResult& c = cold->solve(q.problem);
    ASSERT_TRUE(c.isSolutionUsable()) << c.message;
    EXPECT_LE((c.x - q.x).lpNorm<Eigen::Infinity>(), 1e-7);
    const qp::QpResult& ip = ipopt->solve(q.problem);
    ASSERT_TRUE(ip.isSolutionUsable()) << ip.message;
    EXPECT_LE((ip.x - q.x).lpNorm<Eigen::Infinity>(), 1e-5);
  }
  for (const char* hints : {"", " --no-hints"}) {
    SCOPED_TRACE(hints[0] ? "without hints" : "with hints");
    r = telewalk::testing::runTelewalk("bench solvers --problems " + (dir / "rec").string() +
                                       " --solvers active-set --limit 50 --json" + hints);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = telewalk::io::FlatJson::parse(r.out);
    ASSERT_EQ(j.arraySize("sets"), 2) << r.out;
    EXPECT_EQ(j.string("sets[0].stream"), "wbqp");
    EXPECT_EQ(j.string("sets[1].stream"), "mpc");
    for (int s = 0; s < 2; ++s)
      for (int m = 0; m < 2; ++m) {
        const std::string p = "sets[" + std::to_string(s) + "].results[" + std::to_string(m) + "].";
        EXPECT_EQ(j.number(p + "solved", 0), 50) << p;
        EXPECT_LE(j.number(p + "objective_error.worst", 1), 1e-9) << p;  // against the recorded objective
      }
  }
  fs::remove_all(dir);
}

// One test (one process): ctest runs each TEST in its own process, and the walk takes ~10 s.
TEST(RecordQp, ShortWalkIsRecordedRoundTripsAndReplays) {
  {
    SCOPED_TRACE("every cycle is recorded, with an index");
    everyCycleIsRecordedWithAnIndex();
  }
  {
    SCOPED_TRACE("files round-trip exactly and re-solve to the recorded solution");
    filesRoundTripExactlyAndResolveToTheRecordedSolution();
  }
  {
    SCOPED_TRACE("warm replay in sequence reproduces the run");
    warmReplayInSequenceReproducesTheRun();
  }
  {
    SCOPED_TRACE("bench solvers replays the recording through every backend");
    benchSolversReplaysTheRecording();
  }
  {
    SCOPED_TRACE("bench solvers --repeat");
    benchSolversRepeatsEachSolveFromTheSameState();
  }
}

TEST(RecordQp, TheMpcStreamIsRecordedAndReplayedBesideTheWholeBodyOne) { mpcStreamIsRecordedBesideTheWholeBodyOne(); }

}  // namespace
