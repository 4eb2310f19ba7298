// Issue 23: a deploy bundle walks only as checked. A bundle is written as `telewalk deploy` writes it
// (without running the checks, which take minutes: their lines are given), loads, and each tampering
// is refused at its key and line: [deploy] solver against [solver] name, a solver the checks never
// ran, checks = [], a control period other than the checked one, a --solver override; and (issue 28) its
// robot's files: an edited URDF, a missing file, a [robot] description outside the bundle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/config.hpp"
#include "io/sha256.hpp"
#include "runtime/deploy_bundle.hpp"
#include "runtime/run_recorder.hpp"

namespace telewalk::runtime {
namespace {

namespace fs = std::filesystem;

class DeployBundle : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("telewalk_bundle_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    BundleContents b;
    b.walk_config = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
    b.robot = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";
    b.solver = "active-set";
    b.info.telewalk_version = telewalkVersion();
    b.info.solver = "active-set";
    b.info.period_s = 0.01;
    b.info.checks = {"solve check (active-set): 10 problems", "cycle check (active-set): 300 cycles"};
    text_ = readAll(writeDeployBundle(dir_, b));
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string readAll(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Loads the bundle with `from` replaced by `to`; "" when it loads, else the error's text.
  std::string load(const std::string& from = "", const std::string& to = "", const std::string& solver_override = "") {
    std::string t = text_;
    if (!from.empty()) {
      const auto at = t.find(from);
      EXPECT_NE(at, std::string::npos) << from << " not in\n" << text_;
      if (at != std::string::npos) t.replace(at, from.size(), to);
    }
    const fs::path p = dir_ / "variant.toml";
    std::ofstream(p) << t;
    try {
      const io::ConfigFile f = io::ConfigFile::load(p);
      (void)SimulatedRobotConfig::load(f.root(), solver_override);
    } catch (const io::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
  std::string text_;
};

TEST_F(DeployBundle, LoadsAsWritten) { EXPECT_EQ(load(), ""); }

TEST_F(DeployBundle, DeploySolverDifferingFromTheSolverTable) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"solver = 'active-set'\nsolver_library",
                                                                     "solver = 'ipopt'\nsolver_library"},
                                 {"name = 'active-set'", "name = 'ipopt'"}}) {
    const std::string e = load(from, to);
    EXPECT_NE(e.find("variant.toml:"), std::string::npos) << e;
    EXPECT_NE(e.find("solver.name"), std::string::npos) << e;
    EXPECT_NE(e.find("differs from [deploy] solver"), std::string::npos) << e;
  }
}

TEST_F(DeployBundle, ASolverTheChecksNeverRan) {
  // Both names changed: the check lines still say which solver they ran.
  std::string t = text_;
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"solver = 'active-set'\nsolver_library",
                                                                     "solver = 'ipopt'\nsolver_library"},
                                 {"name = 'active-set'", "name = 'ipopt'"}}) {
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
  }
  text_ = t;
  std::string e = load();
  EXPECT_NE(e.find("deploy.checks"), std::string::npos) << e;
  EXPECT_NE(e.find("ran solver 'active-set', not [deploy] solver = 'ipopt'"), std::string::npos) << e;
}

TEST_F(DeployBundle, ASolverOverride) {
  const std::string e = load("", "", "ipopt");
  EXPECT_NE(e.find("--solver"), std::string::npos) << e;
  EXPECT_NE(e.find("'ipopt' was never checked"), std::string::npos) << e;
  EXPECT_EQ(load("", "", "active-set"), "");
}

TEST_F(DeployBundle, NoChecks) {
  const auto from = text_.find("checks = ");
  ASSERT_NE(from, std::string::npos);
  const auto to = text_.find(']', from);
  const std::string e = load(text_.substr(from, to + 1 - from), "checks = []");
  EXPECT_NE(e.find("deploy.checks"), std::string::npos) << e;
  EXPECT_NE(e.find("no solve check"), std::string::npos) << e;
}

TEST_F(DeployBundle, AControlPeriodOtherThanTheCheckedOne) {
  const std::string e = load("control_period_s = 0.01", "control_period_s = 0.005");
  EXPECT_NE(e.find("deploy.period_s"), std::string::npos) << e;
  EXPECT_NE(e.find("never checked"), std::string::npos) << e;
}

TEST_F(DeployBundle, AnEditedUrdfIsRefusedNamingTheFileAndBothDigests) {
  const fs::path urdf = dir_ / "robot" / "icub.urdf";
  const std::string deployed = io::sha256HexOfFile(urdf);
  std::ofstream(urdf, std::ios::app) << "<!-- edited -->\n";
  const std::string e = load();
  EXPECT_NE(e.find("deploy.files_sha256"), std::string::npos) << e;
  EXPECT_NE(e.find(urdf.string()), std::string::npos) << e;
  EXPECT_NE(e.find(deployed), std::string::npos) << e;
  EXPECT_NE(e.find(io::sha256HexOfFile(urdf)), std::string::npos) << e;
}

TEST_F(DeployBundle, AMissingFileOrARobotOutsideTheBundleIsRefused) {
  const std::string elsewhere = "description = '" TELEWALK_SOURCE_DIR "/models/icub/robot.toml'";
  std::string e = load("description = 'robot/robot.toml'", elsewhere);
  EXPECT_NE(e.find("robot.description"), std::string::npos) << e;
  EXPECT_NE(e.find("not one of the bundle's files"), std::string::npos) << e;
  fs::remove(dir_ / "robot" / "icub.urdf");
  e = load();
  EXPECT_NE(e.find("deploy.files"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
}

TEST_F(DeployBundle, ARobotOverrideIsRefused) {
  const fs::path p = dir_ / "variant.toml";
  std::ofstream(p) << text_;
  const io::ConfigFile f = io::ConfigFile::load(p);
  try {
    (void)SimulatedRobotConfig::load(f.root(), "", TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
    ADD_FAILURE() << "a bundle walked another robot than its own";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "--robot") << e.what();
  }
}

// A robot whose URDF names meshes: relative ones travel with the bundle (and are checked), a package://
// one cannot and is said so.
TEST(DeployBundleMeshes, RelativeMeshesAreCopiedAndChecked) {
  const fs::path dir = fs::temp_directory_path() / ("telewalk_bundle_mesh_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "robot_src" / "meshes");
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf");
  std::stringstream urdf;
  urdf << in.rdbuf();
  std::string text = urdf.str();
  const std::string box = "<geometry><box size=\"0.11 0.2 0.13\"/></geometry>";
  ASSERT_NE(text.find(box), std::string::npos);
  text.replace(text.find(box), box.size(), "<geometry><mesh filename=\"meshes/base.stl\"/></geometry>");
  text.replace(text.find("</link>"), 7,
               "<visual><geometry><mesh filename=\"package://icub/meshes/head.stl\"/></geometry></visual></link>");
  std::ofstream(dir / "robot_src" / "icub.urdf") << text;
  std::ofstream(dir / "robot_src" / "meshes" / "base.stl") << "solid base\nendsolid base\n";
  fs::copy_file(TELEWALK_SOURCE_DIR "/models/icub/robot.toml", dir / "robot_src" / "robot.toml");
  BundleContents b;
  b.walk_config = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  b.robot = dir / "robot_src" / "robot.toml";
  b.solver = "active-set";
  b.info.telewalk_version = telewalkVersion();
  b.info.solver = "active-set";
  b.info.period_s = 0.01;
  b.info.checks = {"solve check (active-set): 10 problems", "cycle check (active-set): 300 cycles"};
  std::vector<std::string> notes;
  const fs::path out = writeDeployBundle(dir / "bundle", b, &notes);
  EXPECT_TRUE(fs::exists(dir / "bundle" / "robot" / "meshes" / "base.stl"));
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("package://icub/meshes/head.stl"), std::string::npos) << notes[0];
  const io::ConfigFile f = io::ConfigFile::load(out);
  const auto info = readDeployInfo(f.root());
  ASSERT_TRUE(info);
  EXPECT_NE(std::find(info->files.begin(), info->files.end(), "robot/meshes/base.stl"), info->files.end());
  std::ofstream(dir / "bundle" / "robot" / "meshes" / "base.stl", std::ios::app) << "edited\n";
  try {
    (void)readDeployInfo(io::ConfigFile::load(out).root());
    ADD_FAILURE() << "an edited mesh was not noticed";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("base.stl was edited after the deploy"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(BundleText, FloatsAreTheShortestTextThatReadsBack) {
  EXPECT_EQ(withShortestFloats("a = 0.59999999999999998\n"), "a = 0.6\n");
  EXPECT_EQ(withShortestFloats("a = [1.0000000000000001e-08, -2.5, 3]\n"), "a = [1e-08, -2.5, 3]\n");
  EXPECT_EQ(withShortestFloats("s = 'p99 0.59999999999999998 us' # 0.59999999999999998\n"),
            "s = 'p99 0.59999999999999998 us' # 0.59999999999999998\n");
  EXPECT_EQ(withShortestFloats("d = \"x \\\" 0.10000000000000001\"\nh = 0x1E\nt = 2026-12-25T07:00:00Z\n"),
            "d = \"x \\\" 0.10000000000000001\"\nh = 0x1E\nt = 2026-12-25T07:00:00Z\n");
  EXPECT_EQ(withShortestFloats("x = 2.0\ny = 1e+300\n"), "x = 2.0\ny = 1e+300\n");
}

}  // namespace
}  // namespace telewalk::runtime
