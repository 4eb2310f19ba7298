// Issue 28, the command line as a user meets it: --version and the version in JSON summaries, errors as
// one JSON object under --json, a bad option value blamed on the option, output folders that are not
// empty refused without --force, the shifted geometric mean normalised to the best backend, and a
// deploy bundle that moves with its robot (and is refused once its URDF is edited).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>

#include "cli_support.hpp"
#include "io/json_reader.hpp"
#include "runtime/deploy_bundle.hpp"
#include "solvers/maros_meszaros.hpp"
#include "io/sha256.hpp"
#include "solvers/qp_problem.hpp"

namespace {

namespace fs = std::filesystem;
using telewalk::testing::readAll;
using telewalk::testing::runTelewalk;

class Ux : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = telewalk::testing::freshTestFolder("telewalk_ux_");
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Two small QPs for `bench solvers`.
  void writeProblems(const fs::path& folder) {
    fs::create_directories(folder);
    for (int k = 0; k < 2; ++k) {
      telewalk::qp::QpProblem p;
      p.resize(4, 1);
      p.H.setIdentity();
      p.H(0, 0) = 1.0 + k;
      p.g.setConstant(-1);
      p.A.setOnes();
      p.lbA << -1;
      p.ubA << 1;
      p.lb.setConstant(-telewalk::qp::kInfinity);
      p.ub.setConstant(telewalk::qp::kInfinity);
      telewalk::qp::writeMarosMeszaros((folder / ("p" + std::to_string(k) + ".mat")).string(), p);
    }
  }
  fs::path dir_;
};

TEST_F(Ux, VersionIsPrintedAndInJsonSummaries) {
  auto r = runTelewalk("--version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("telewalk " + telewalk::runtime::telewalkVersion()), std::string::npos) << r.out;
  r = runTelewalk("model check " TELEWALK_SOURCE_DIR "/models/icub/robot.toml --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(telewalk::io::FlatJson::parse(r.out).string("telewalk_version"), telewalk::runtime::telewalkVersion());
}

TEST_F(Ux, JsonErrorsAreOneObjectWithFileLineAndKey) {
  // A robot TOML whose name is a number: a ConfigError at robot.name, line 3.
  std::string robot = readAll(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  robot.replace(robot.find("name = \"icub-2.5-telewalk\""), std::string("name = \"icub-2.5-telewalk\"").size(), "name = 5");
  robot.replace(robot.find("urdf = \"icub.urdf\""), std::string("urdf = \"icub.urdf\"").size(),
                "urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"");
  const fs::path bad = dir_ / "robot.toml";
  std::ofstream(bad) << robot;
  auto r = runTelewalk("model check " + bad.string() + " --json");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  auto j = telewalk::io::FlatJson::parse(r.out);
  EXPECT_FALSE(j.string("error").empty()) << r.out;
  EXPECT_EQ(j.string("file"), bad.string()) << r.out;
  EXPECT_EQ(j.number("line", 0), 3) << r.out;
  EXPECT_NE(j.string("key").find("name"), std::string::npos) << r.out;
  EXPECT_FALSE(r.err.empty()) << "the text line stays on stderr";
  // A usage error, and an error with no file: still one object, the exit code unchanged.
  r = runTelewalk("walk --no-such-option --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --rates 100,abc --json");
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  j = telewalk::io::FlatJson::parse(r.out);
  EXPECT_EQ(j.string("key"), "--rates") << r.out;
  EXPECT_FALSE(j.has("file") && !j.string("file").empty()) << r.out;
}

TEST_F(Ux, BadOptionValuesAreBlamedOnTheOption) {
  auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --rates 100,abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--rates"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'abc'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stod"), std::string::npos) << r.err;
  r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --rates 100hz");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'100hz'"), std::string::npos) << r.err;
  r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --solver qpoases");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--solver"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("qpoases"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("solver.name"), std::string::npos) << "the file is not at fault: " << r.err;
  r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --solvers active-set,qpoases");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--solvers"), std::string::npos) << r.err;
}

TEST_F(Ux, NonEmptyReportFolderIsRefusedWithoutForce) {
  writeProblems(dir_ / "qps");
  const fs::path report = dir_ / "report";
  fs::create_directories(report);
  std::ofstream(report / "earlier.md") << "an earlier report\n";
  const std::string bench = "bench solvers --problems " + (dir_ / "qps").string() + " --solvers active-set --report " +
                            report.string();
  auto r = runTelewalk(bench);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--report"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not empty"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(report / "report.md"));
  r = runTelewalk(bench + " --force");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(report / "report.md"));
  EXPECT_TRUE(fs::exists(report / "earlier.md")) << "--force replaces files of the same names only";
}

TEST_F(Ux, ShiftedGeometricMeanIsNormalisedToTheBestBackend) {
  writeProblems(dir_ / "qps");
  const std::string bench =
      "bench solvers --problems " + (dir_ / "qps").string() + " --solvers active-set,nlopt-slsqp --repeat 3";
  auto r = runTelewalk(bench + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = telewalk::io::FlatJson::parse(r.out);
  const int n = j.arraySize("sets[0].results");
  ASSERT_EQ(n, 4) << r.out;  // 2 backends x cold, warm
  for (const std::string mode : {"cold", "warm"}) {
    double best = 1e300, previous = 0;
    int rows = 0;
    for (int k = 0; k < n; ++k) {
      const std::string row = "sets[0].results[" + std::to_string(k) + "].";
      if (j.string(row + "mode") != mode) continue;
      const double x = j.number(row + "shifted_geometric_mean_normalised", -1);
      EXPECT_GE(x, previous) << "rows of a mode from the best down: " << r.out;
      if (rows == 0) {
        EXPECT_DOUBLE_EQ(x, 1.0) << "the best backend of a mode is 1.0: " << r.out;
      }
      previous = x;
      best = std::min(best, x);
      ++rows;
      // --repeat 3: the spread of the runs' shifted geometric means.
      const double mean = j.number(row + "repeat_shifted_geometric_mean_us.mean", -1);
      EXPECT_GT(mean, 0) << r.out;
      EXPECT_GE(j.number(row + "repeat_shifted_geometric_mean_us.stddev", -1), 0) << r.out;
      EXPECT_NEAR(j.number(row + "repeat_shifted_geometric_mean_us.cv", -1),
                  j.number(row + "repeat_shifted_geometric_mean_us.stddev", 0) / mean, 1e-9);
    }
    EXPECT_EQ(rows, 2) << mode;
    EXPECT_DOUBLE_EQ(best, 1.0) << mode;
  }
  r = runTelewalk(bench + " --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << "a header and 4 rows: " << r.out;
  EXPECT_NE(r.out.find("shifted_geometric_mean_normalised"), std::string::npos) << r.out;
  r = runTelewalk(bench + " --format md");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| active-set |"), std::string::npos) << r.out;
}

// A bundle written as `deploy` writes it (the checks' lines stand in for the minutes of checks, which
// tests/apps/deploy_test.cpp runs), copied elsewhere, walks; once its URDF is edited it is refused.
TEST_F(Ux, DeployBundleMovesWithItsRobotAndAnEditedUrdfIsRefused) {
  namespace rt = telewalk::runtime;
  rt::BundleContents b;
  b.walk_config = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  b.robot = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";
  b.solver = "active-set";
  b.settings["max_iterations"] = std::int64_t{300};
  b.info.telewalk_version = rt::telewalkVersion();
  b.info.solver = "active-set";
  b.info.solver_library = "test";
  b.info.cpu = rt::cpuModel();
  b.info.written_utc = "2026-12-25T07:00:00Z";
  b.info.period_s = 0.01;
  b.info.checks = {"solve check (active-set): written by the test", "cycle check (active-set): written by the test"};
  const fs::path written = dir_ / "written";
  rt::writeDeployBundle(written, b);
  const std::string text = readAll(written / "controller.toml");
  EXPECT_FALSE(std::regex_search(text, std::regex(R"(\d\.\d{15,})"))) << "floats as the shortest text:\n" << text;
  EXPECT_EQ(text.find(".."), std::string::npos) << "nothing points back into the checkout:\n" << text;
  EXPECT_TRUE(fs::exists(written / "robot" / "robot.toml"));
  EXPECT_TRUE(fs::exists(written / "robot" / "icub.urdf"));

  const fs::path moved = dir_ / "elsewhere" / "bundle";
  fs::create_directories(moved.parent_path());
  fs::copy(written, moved, fs::copy_options::recursive);
  fs::remove_all(written);
  auto r = runTelewalk("walk --config " + (moved / "controller.toml").string() + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  const auto j = telewalk::io::FlatJson::parse(r.out);
  EXPECT_EQ(j.boolean("scenario_completed"), true) << r.out;
  EXPECT_EQ(j.string("deploy_bundle.solver"), "active-set") << r.out;
  EXPECT_EQ(j.string("deploy_bundle.checked_utc"), "2026-12-25T07:00:00Z") << r.out;
  EXPECT_NE(j.string("deploy_bundle.path").find("elsewhere"), std::string::npos) << r.out;

  const fs::path urdf = moved / "robot" / "icub.urdf";
  const std::string before = telewalk::io::sha256HexOfFile(urdf);
  std::ofstream(urdf, std::ios::app) << "<!-- edited after the deploy -->\n";
  const std::string after = telewalk::io::sha256HexOfFile(urdf);
  r = runTelewalk("walk --config " + (moved / "controller.toml").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(urdf.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(before), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(after), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("files_sha256"), std::string::npos) << r.err;
}

}  // namespace
