// robot.toml loading: the shipped file loads; every kind of bad input gives one ConfigError that
// names the file, the line and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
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

TEST_F(RobotTomlTest, ShippedIcubDeclaresItsSolesAndGroups) {
  const RobotDescription r = RobotDescription::load(kShipped);
  EXPECT_EQ(r.contact.source, RobotContact::Source::Declared);
  EXPECT_DOUBLE_EQ(r.contact.sole[0].x_min, -0.068);
  EXPECT_DOUBLE_EQ(r.contact.sole[0].x_max, 0.131);
  EXPECT_DOUBLE_EQ(r.contact.sole[1].y_min, -0.053);
  EXPECT_TRUE(r.contact.zmp_box_declared);
  EXPECT_DOUBLE_EQ(r.contact.zmp_offset.x(), 0.015);
  // The declared soles are the URDF's foot boxes (the base model has them too).
  EXPECT_EQ(r.model.collisionShapes().size(), 2u);
  // CoM height at the home posture: the value the walk configs used to carry by hand (0.513 m).
  EXPECT_NEAR(r.derived.com_height_m, 0.513, 0.005);
  EXPECT_NEAR(r.derived.omega_radps, std::sqrt(9.81 / r.derived.com_height_m), 1e-12);
  ASSERT_EQ(r.groups.size(), 5u);
  EXPECT_EQ(r.joint_role[r.model.jointIndex("l_knee")], JointRole::Leg);
  EXPECT_EQ(r.joint_role[r.model.jointIndex("neck_yaw")], JointRole::Neck);
  EXPECT_EQ(r.groups[r.joint_group[r.model.jointIndex("r_elbow")]].posture_weight, 0.15);
  for (int j = 0; j < r.model.nJoints(); ++j) EXPECT_GE(r.joint_group[j], 0) << r.model.joint(j).name;
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

TEST(ErgoCubToml, LoadsWithSolesFromTheFootBoxes) {
  const RobotDescription r = RobotDescription::load(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  EXPECT_GE(r.model.totalMass(), 55.0);
  EXPECT_LE(r.model.totalMass(), 57.0);
  EXPECT_EQ(r.model.nJoints(), 26);
  EXPECT_EQ(r.model.frame(r.frames.left_hand).name, "l_hand_palm");
  // 30 finger joints, all locked inside their ranges (which exclude 0), plus the wrists.
  int fingers = 0;
  for (const auto& [name, v] : r.model.lockedJoints())
    if (name.find("_prox") != std::string::npos || name.find("_mid") != std::string::npos ||
        name.find("_dist") != std::string::npos) {
      ++fingers;
      EXPECT_GT(v, 0.04) << name;
    }
  EXPECT_EQ(fingers, 30);
  // No [contact]: the front and rear boxes (0.117 x 0.1 m, 2 mm above the sole frame) merged into the foot.
  EXPECT_EQ(r.contact.source, RobotContact::Source::CollisionBoxes);
  EXPECT_NE(r.contact.detail.find("l_foot_front"), std::string::npos) << r.contact.detail;
  EXPECT_NE(r.contact.detail.find("r_foot_rear"), std::string::npos) << r.contact.detail;
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(r.contact.sole[f].x_max - r.contact.sole[f].x_min, 2 * 0.117, 1e-9);
    EXPECT_NEAR(r.contact.sole[f].y_max - r.contact.sole[f].y_min, 0.1, 1e-9);
    EXPECT_NEAR(r.contact.sole[f].z, 0.002, 1e-9);
  }
  EXPECT_FALSE(r.contact.zmp_box_declared);
  // A larger robot: CoM height derived at its home posture (hip 10, knee -42, ankle -25, torso 10 deg).
  EXPECT_GT(r.derived.com_height_m, 0.62);
  EXPECT_LT(r.derived.com_height_m, 0.75);
  // The neck's placeholder limits are capped, with a warning.
  const int neck = r.model.jointIndex("neck_pitch");
  EXPECT_GE(r.model.joint(neck).effort_limit, 1e4);
  EXPECT_DOUBLE_EQ(r.effort_limits[neck], 20.0);
  EXPECT_DOUBLE_EQ(r.velocity_limits[neck], 3.0);
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("neck_pitch"), std::string::npos) << r.warnings[0];
}

TEST(ErgoCubToml, AFingerLeftAtZeroIsOutsideItsRange) {
  // The finger ranges exclude 0: a finger joint that is not listed (locked at 0) is an error.
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  std::string t(std::istreambuf_iterator<char>(in), {});
  t.replace(t.find("l_index_mid = 10.0\n"), 19, "");
  t.replace(t.find("urdf = \"ergocub.urdf\""), 21, "urdf = \"" TELEWALK_SOURCE_DIR "/models/ergocub/ergocub.urdf\"");
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_ergocub_finger_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  try {
    RobotDescription::load(path);
    FAIL() << "a finger locked at 0 was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "joints.locked_deg");
    EXPECT_NE(e.reason().find("'l_index_mid' at 0 (not listed: locked at 0) is outside its limits"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST_F(RobotTomlTest, LockedOutsideItsLimits) {
  expectError(replace("l_wrist_pitch = 0.0", "l_wrist_pitch = 40.0"), "joints.locked_deg", "outside its limits");
}

TEST_F(RobotTomlTest, ContactBackBeyondFront) {
  expectError(replace("left_sole_x = [-0.068, 0.131]", "left_sole_x = [0.131, -0.068]"), "contact.left_sole_x",
              "back < front");
}

TEST_F(RobotTomlTest, ContactRightBeyondLeft) {
  expectError(replace("right_sole_y = [-0.053, 0.045]", "right_sole_y = [0.045, -0.053]"), "contact.right_sole_y",
              "right < left");
}

TEST_F(RobotTomlTest, ContactMissingKey) {
  expectError(replace("right_sole_x = [-0.068, 0.131]\n", ""), "contact.right_sole_x", "missing", false);
}

TEST_F(RobotTomlTest, ZmpBoxOutsideTheSole) {
  expectError(replace("left_zmp_x = [-0.02, 0.05]", "left_zmp_x = [-0.1, 0.05]"), "contact.left_zmp_x", "inside");
}

TEST_F(RobotTomlTest, NoContactTableUsesTheFootBoxes) {
  const auto a = text_.find("[contact]"), b = text_.find("[joint_groups.legs]");
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << std::string(text_).erase(a, b - a);
  const RobotDescription r = RobotDescription::load(path);
  EXPECT_EQ(r.contact.source, RobotContact::Source::CollisionBoxes);
  EXPECT_NEAR(r.contact.sole[0].x_min, -0.068, 1e-12);
  EXPECT_NEAR(r.contact.sole[0].y_max, 0.053, 1e-12);
  EXPECT_NEAR(r.contact.sole[1].y_min, -0.053, 1e-12);
  EXPECT_NEAR(r.contact.sole[0].z, 0.0, 1e-12);
}

TEST_F(RobotTomlTest, NoContactSource) {
  // The mesh-only realistic variant (like the public iCub URDF) without [contact]: nothing to stand on.
  std::string t = withUrdf(TELEWALK_REALISTIC_URDF);
  const auto a = t.find("[contact]"), b = t.find("[joint_groups.legs]");
  t.erase(a, b - a);
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << t;
  try {
    RobotDescription::load(path);
    FAIL() << "loaded a robot with no contact source";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_EQ(e.key(), "contact");
    EXPECT_GT(e.line(), 0);
    for (const char* s : {"no [contact]", "l_sole", "mesh", "left_sole_x = [back, front]", "right_sole_y"})
      EXPECT_NE(e.reason().find(s), std::string::npos) << s << " in " << e.what();
  }
}

TEST_F(RobotTomlTest, RealisticVariantWithContactLoads) {
  // Mesh-only geometry, root x backward: [contact] is the only contact source, and the CoM height
  // derived at the home posture is the base model's (the same physical robot).
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << withUrdf(TELEWALK_REALISTIC_URDF);
  const RobotDescription r = RobotDescription::load(path);
  EXPECT_EQ(r.model.collisionShapes().size(), 0u);
  EXPECT_GT(r.model.nMeshCollisions(), 0);
  EXPECT_EQ(r.contact.source, RobotContact::Source::Declared);
  const RobotDescription base = RobotDescription::load(kShipped);
  EXPECT_NEAR(r.derived.com_height_m, base.derived.com_height_m, 1e-9);
}

TEST_F(RobotTomlTest, GroupWithUnknownJoint) {
  expectError(replace("joints = [\"torso_pitch\", \"torso_roll\", \"torso_yaw\"]",
                      "joints = [\"torso_pitch\", \"torso_rol\", \"torso_yaw\"]"),
              "joint_groups.torso.joints", "'torso_rol' is not a controlled joint");
}

TEST_F(RobotTomlTest, GroupWithLockedJoint) {
  expectError(replace("joints = [\"l_elbow\", \"r_elbow\"]", "joints = [\"l_elbow\", \"l_wrist_pitch\"]"),
              "joint_groups.elbows.joints", "it is locked");
}

TEST_F(RobotTomlTest, JointInTwoGroups) {
  expectError(replace("joints = [\"l_elbow\", \"r_elbow\"]", "joints = [\"l_elbow\", \"neck_yaw\"]"),
              "joint_groups.neck.joints", "already in group 'elbows'");
}

TEST_F(RobotTomlTest, GroupBadRole) {
  expectError(replace("role = \"neck\"", "role = \"head\""), "joint_groups.neck.role", "expected one of");
}

TEST_F(RobotTomlTest, GroupNegativeGain) {
  expectError(replace("servo_kp = 300.0\nservo_kd = 3.0\nposture_weight = 0.15", "servo_kp = -300.0\nservo_kd = 3.0\nposture_weight = 0.15"),
              "joint_groups.elbows.servo_kp", "expected a value in");
}

TEST_F(RobotTomlTest, NoNeckGroupTurnsTheNeckTaskOff) {
  const auto a = text_.find("[joint_groups.neck]");
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << std::string(text_).erase(a);
  const RobotDescription r = RobotDescription::load(path);
  EXPECT_FALSE(r.hasRole(JointRole::Neck));
  EXPECT_EQ(r.joint_group[r.model.jointIndex("neck_pitch")], -1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("neck"), std::string::npos);
}

TEST_F(RobotTomlTest, LimitsCapOutOfRange) {
  expectError(text_ + "\n[limits]\neffort_cap_nm = 1e5\n", "limits.effort_cap_nm", "expected a value in");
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

// Issue 23: bad contact geometry and groups, each at its key (these crashed, hung or were accepted).
class RobotTomlHardening : public RobotTomlTest {
 protected:
  // Without the declared ZMP boxes (which must lie inside the soles, and would be blamed first).
  void dropZmpBoxes() {
    for (const char* line : {"left_zmp_x = [-0.02, 0.05]\n", "left_zmp_y = [-0.045, 0.05]\n",
                             "right_zmp_x = [-0.02, 0.05]\n", "right_zmp_y = [-0.05, 0.045]\n"})
      text_ = replace(line, "");
  }
};

TEST_F(RobotTomlHardening, JointListedTwiceInOneGroup) {
  // Used to index the groups past their end (segfault).
  expectError(replace("joints = [\"l_elbow\", \"r_elbow\"]", "joints = [\"l_elbow\", \"r_elbow\", \"l_elbow\"]"),
              "joint_groups.elbows.joints", "'l_elbow' is listed twice");
}

TEST_F(RobotTomlHardening, SoleFarLargerThanTheFoot) {
  // [-1.9, 1.9] m hung the walk: a sole wider or longer than the leg is long is no foot.
  expectError(replace("left_sole_y = [-0.045, 0.053]", "left_sole_y = [-1.9, 1.9]"), "contact.left_sole_y",
              "expected at most the CoM height");
  expectError(replace("left_sole_x = [-0.068, 0.131]", "left_sole_x = [-1.9, 1.9]"), "contact.left_sole_x",
              "expected at most the CoM height");
}

TEST_F(RobotTomlHardening, SoleReachingUnderTheOtherFoot) {
  expectError(replace("left_sole_y = [-0.045, 0.053]", "left_sole_y = [-0.2, 0.053]"), "contact.left_sole_y",
              "reaches under the other foot");
  expectError(replace("right_sole_y = [-0.053, 0.045]", "right_sole_y = [-0.053, 0.2]"), "contact.right_sole_y",
              "reaches under the other foot");
}

TEST_F(RobotTomlHardening, SoleWithoutItsFrameOrigin) {
  dropZmpBoxes();
  expectError(replace("left_sole_x = [-0.068, 0.131]", "left_sole_x = [0.05, 0.131]"), "contact.left_sole_x",
              "does not contain the sole frame's origin");
  expectError(replace("right_sole_y = [-0.053, 0.045]", "right_sole_y = [0.01, 0.1]"), "contact.right_sole_y",
              "does not contain the sole frame's origin");
}

TEST_F(RobotTomlHardening, SoleWithoutArea) {
  dropZmpBoxes();
  for (const char* tiny : {"[0.0, 1e-9]", "[-1e-310, 1e-310]"})
    expectError(replace("right_sole_x = [-0.068, 0.131]", std::string("right_sole_x = ") + tiny), "contact.right_sole_x",
                "a sole with an area");
}

TEST_F(RobotTomlHardening, NominalZmpOutsideTheZmpBox) {
  expectError(replace("zmp_offset = [0.015, 0.0]", "zmp_offset = [0.4, 0.0]"), "contact.zmp_offset",
              "outside the left foot's ZMP box");
  expectError(replace("zmp_offset = [0.015, 0.0]", "zmp_offset = [0.015, -0.048]"), "contact.zmp_offset",
              "outside the left foot's ZMP box");
}

TEST_F(RobotTomlTest, GaitSizesAreDerivedUnlessTheRobotGivesThem) {
  // The shipped iCub keeps its reference implementation's sizes in [gait]; without it they are derived.
  const auto path = dir_ / "robot.toml";
  const auto gait = text_.find("\n[gait]");
  ASSERT_NE(gait, std::string::npos);
  std::ofstream(path) << std::string(text_).erase(gait);
  const RobotDescription derived = RobotDescription::load(path);
  const RobotGait& g = derived.derived.gait;
  EXPECT_EQ(g.source, "derived from the model");
  // The soles' origins 0.14 m apart at the hips, 0.146 m with the home posture's hip roll; the leg
  // from the hip pitch axis to the sole is 0.2345 + 0.2005 + 0.0645 m in the URDF.
  EXPECT_NEAR(g.step_width_m, 0.146, 0.001);
  EXPECT_NEAR(g.min_step_width_m, g.step_width_m - 0.01, 1e-12);
  EXPECT_NEAR(g.leg_length_m, 0.4995, 1e-9);
  EXPECT_NEAR(g.max_step_length_m, std::hypot(g.step_width_m, 0.24 * 0.4995), 1e-9);
  // Toe-in: asin((w - inner edges 0.045 + 0.045 - 1 cm) / sole front 0.131).
  EXPECT_NEAR(g.max_turn_per_step_deg, std::asin((g.step_width_m - 0.1) / 0.131) * 180 / std::numbers::pi, 1e-9);
  const RobotDescription given = RobotDescription::load(kShipped);
  EXPECT_EQ(given.derived.gait.step_width_m, 0.16);
  // Not given: the turn follows from the given width, asin((0.16 - 0.1) / 0.131).
  EXPECT_NEAR(given.derived.gait.max_turn_per_step_deg, std::asin(0.06 / 0.131) * 180 / std::numbers::pi, 1e-9);
  EXPECT_NE(given.derived.gait.source.find("[gait]"), std::string::npos);
  expectError(replace("min_step_width_m = 0.15", "min_step_width_m = 0.17"), "gait.min_step_width_m", "<= step_width_m");
  expectError(replace("max_step_length_m = 0.20", "max_step_length_m = 0.15"), "gait.max_step_length_m", "< max_step_length_m");
  expectError(replace("max_step_length_m = 0.20", "max_step_length_m = 0.20\nmax_turn_per_step_deg = 95.0"),
              "gait.max_turn_per_step_deg", "expected a value in");
}

// [frames] as offsets from a link (issue 27): a sole frame the URDF lacks is declared in the robot TOML.
class RobotTomlFrameOffsets : public RobotTomlTest {
 protected:
  RobotDescription load(const std::string& text) {
    const auto path = dir_ / "robot.toml";
    std::ofstream(path) << text;
    return RobotDescription::load(path);
  }
};

TEST_F(RobotTomlFrameOffsets, AnOffsetFromTheFootIsTheUrdfSoleLink) {
  // l_sole is a fixed link 0.0645 m under l_foot in the URDF: the same frame declared as an offset.
  const RobotDescription urdf_sole = load(text_);
  const RobotDescription offset_sole = load(replace(
      "left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", xyz = [0.0, 0.0, -0.0645], rpy = [0.0, 0.0, 0.0] }"));
  const Frame& a = urdf_sole.model.frame(urdf_sole.frames.left_sole);
  const Frame& b = offset_sole.model.frame(offset_sole.frames.left_sole);
  EXPECT_EQ(b.name, "left_sole");
  EXPECT_EQ(a.body, b.body);
  EXPECT_TRUE(a.X_body_frame.isApprox(b.X_body_frame, 1e-12));
  EXPECT_EQ(offset_sole.model.nFrames(), urdf_sole.model.nFrames() + 1);
  EXPECT_NEAR(offset_sole.derived.com_height_m, urdf_sole.derived.com_height_m, 1e-12);
  ASSERT_EQ(offset_sole.options.added_frames.size(), 1u);
  EXPECT_EQ(offset_sole.options.added_frames[0].link, "l_foot");
}

TEST_F(RobotTomlFrameOffsets, RollPitchYawFollowUrdfOrigins) {
  // rpy = [r, p, y] is Rz(y) Ry(p) Rx(r), as in a URDF <origin>; the name key renames the frame.
  const RobotDescription d = load(replace(
      "head = \"head\"", "head = { link = \"head\", name = \"eyes\", xyz = [0.05, 0.0, 0.02], rpy = [0.1, -0.2, 0.3] }"));
  const Frame& eyes = d.model.frame(d.frames.head);
  const Frame& head = d.model.frame(d.model.frameIndex("head"));
  EXPECT_EQ(eyes.name, "eyes");
  const Eigen::Isometry3d X_head_eyes = head.X_body_frame.inverse() * eyes.X_body_frame;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_TRUE(X_head_eyes.linear().isApprox(R, 1e-12));
  EXPECT_TRUE(X_head_eyes.translation().isApprox(Eigen::Vector3d(0.05, 0.0, 0.02), 1e-12));
}

TEST_F(RobotTomlFrameOffsets, BadOffsetsAreBlamedAtTheirKeys) {
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_fot\", xyz = [0.0, 0.0, -0.0645] }"),
              "frames.left_sole.link", "no link named 'l_fot'");
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", xyz = [0.0, nan, -0.0645] }"),
              "frames.left_sole.xyz[1]", "expected a finite number");
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", xyz = [0.0, 0.0] }"),
              "frames.left_sole.xyz", "3");
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", rpy = [0.0, inf, 0.0] }"),
              "frames.left_sole.rpy[1]", "expected a finite number");
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", offset = [0.0, 0.0, 0.0] }"),
              "frames.left_sole.offset", "unknown key");
  expectError(replace("left_sole = \"l_sole\"", "left_sole = { link = \"l_foot\", name = \"r_sole\" }"),
              "frames.left_sole.name", "already has a frame");
  expectError(replace("base = \"root_link\"", "base = { link = \"root_link\" }"), "frames.base",
              "cannot be an offset frame");
}

TEST_F(RobotTomlTest, GroupLimitsReplaceTheUrdfs) {
  const auto path = dir_ / "robot.toml";
  std::ofstream(path) << replace("role = \"neck\"", "role = \"neck\"\neffort_limit_nm = 4.5\nvelocity_limit_radps = 2.5");
  const RobotDescription d = RobotDescription::load(path);
  const int neck = d.model.jointIndex("neck_yaw"), knee = d.model.jointIndex("l_knee");
  EXPECT_EQ(d.effort_limits[neck], 4.5);
  EXPECT_EQ(d.velocity_limits[neck], 2.5);
  EXPECT_EQ(d.velocity_limits[knee], d.model.joint(knee).velocity_limit);
  for (const char* bad : {"velocity_limit_radps = 0.0", "velocity_limit_radps = -1.0", "effort_limit_nm = 0.0",
                          "velocity_limit_radps = nan"})
    expectError(replace("role = \"neck\"", std::string("role = \"neck\"\n") + bad),
                std::string("joint_groups.neck.") + std::string(bad).substr(0, std::string(bad).find(' ')), "expected");
}

}  // namespace
}  // namespace telewalk::model
