// robot.toml loading: the shipped file loads; every kind of bad input gives one ConfigError that
// names the file, the line and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "io/config.hpp"
#include "model/robot_description.hpp"

namespace telewalk::model {
namespace {

const std::filesystem::path kShipped = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class RobotTomlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("telewalk_robot_toml_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    text_ = readFile(kShipped);
    // Point at the shipped URDF by absolute path so the copy can live anywhere.
    text_ = replace("urdf = \"icub.urdf\"", "urdf = \"" + (kShipped.parent_path() / "icub.urdf").string() + "\"");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes `text` and expects loading to fail at `key` with a message containing `what`.
  void expectError(const std::string& text, const std::string& key, const std::string& what, bool line_known = true) {
    const auto path = dir_ / "robot.toml";
    std::ofstream(path) << text;
    try {
      RobotDescription::load(path);
      FAIL() << "expected a ConfigError at " << key;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_EQ(e.key(), key) << e.what();
      if (line_known) {
        EXPECT_GT(e.line(), 0) << e.what();
      }
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }

  std::string replace(const std::string& from, const std::string& to) const {
    const auto pos = text_.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    std::string t = text_;
    return t.replace(pos, from.size(), to);
  }

  // The robot TOML with its urdf key replaced.
  std::string withUrdf(const std::string& urdf) const {
    const auto a = text_.find("urdf = \""), b = text_.find('"', a + 8);
    return std::string(text_).replace(a, b - a + 1, "urdf = \"" + urdf + "\"");
  }

  std::filesystem::path dir_;
  std::string text_;
};

TEST_F(RobotTomlTest, ShippedRobotLoads) {
  const RobotDescription r = RobotDescription::load(kShipped);
  EXPECT_EQ(r.model.nJoints(), 26);
  EXPECT_EQ(r.model.nv(), 32);
  EXPECT_NEAR(r.model.totalMass(), 33.06, 0.5);
  EXPECT_EQ(r.model.frame(r.frames.left_sole).name, "l_sole");
  EXPECT_NEAR(r.home_posture[r.model.jointIndex("l_knee")], -45.25 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(r.model.lockedJoints().size(), 6u);  // the wrists
}

TEST_F(RobotTomlTest, SyntaxErrorHasLineAndColumn) {
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << "[robot]\nname = \"x\"\nurdf = \n";
  try {
    RobotDescription::load(path);
    FAIL();
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("syntax"), std::string::npos) << e.what();
  }
}

TEST_F(RobotTomlTest, MissingFile) {
  EXPECT_THROW(RobotDescription::load(dir_ / "nope.toml"), io::ConfigError);
}

TEST_F(RobotTomlTest, WrongType) { expectError(replace("name = \"icub-2.5-telewalk\"", "name = 3"), "robot.name", "expected a string"); }

TEST_F(RobotTomlTest, UnknownKey) {
  expectError(replace("[frames]", "[frames]\nleft_foot = \"l_sole\""), "frames.left_foot", "unknown key");
}

TEST_F(RobotTomlTest, UnknownControlledJoint) {
  expectError(replace("\"torso_pitch\", \"torso_roll\"", "\"torso_pich\", \"torso_roll\""), "joints.controlled",
              "torso_pich");
}

TEST_F(RobotTomlTest, UnknownLockedJoint) {
  expectError(replace("l_wrist_prosup = 0.0", "l_wrist_prosupp = 0.0"), "joints.locked_deg", "l_wrist_prosupp");
}

TEST_F(RobotTomlTest, UnknownFrame) {
  expectError(replace("left_sole = \"l_sole\"", "left_sole = \"l_foot_sole\""), "frames.left_sole", "l_foot_sole");
}

TEST_F(RobotTomlTest, HomeOutOfRange) {
  expectError(replace("l_knee = -45.25", "l_knee = 45.25"), "home_posture_deg.l_knee", "expected a value in");
}

TEST_F(RobotTomlTest, HomeMissingJoint) {
  expectError(replace("l_knee = -45.25", ""), "home_posture_deg.l_knee", "missing", false);
}

TEST_F(RobotTomlTest, HomeUnknownJoint) {
  expectError(replace("l_knee = -45.25", "l_knee = -45.25\nl_kne = 1.0"), "home_posture_deg.l_kne",
              "not a controlled joint");
}

TEST_F(RobotTomlTest, MissingUrdf) {
  expectError(withUrdf("missing.urdf"), "robot.urdf",
              "does not exist");
}

TEST_F(RobotTomlTest, MalformedUrdf) {
  const auto bad = dir_ / "bad.urdf";
  std::ofstream(bad) << "<robot name='x'>\n<link name='a'>\n</robot>\n";
  expectError(withUrdf("bad.urdf"), "robot.urdf",
              "malformed XML");
}

TEST_F(RobotTomlTest, NanValue) {
  expectError(replace("l_knee = -45.25", "l_knee = nan"), "home_posture_deg.l_knee", "finite");
}

}  // namespace
}  // namespace telewalk::model
