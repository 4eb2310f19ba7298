// Any humanoid (issue 11): the same walk configs walk the iCub, its mesh-only realistic variant (soles
// from [contact]) and the ergoCub-class robot (soles from its foot collision boxes), only the robot
// swapped: no fall, final position error < 0.1 m, no QP failure.
#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

#include "runtime/walk_run.hpp"
#include "apps/cli_support.hpp"

namespace telewalk::runtime {
namespace {

const std::filesystem::path kIcub = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";
const std::filesystem::path kErgoCub = TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml";
const std::filesystem::path kKestrel = TELEWALK_SOURCE_DIR "/models/kestrel/robot.toml";
const std::filesystem::path kShort = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
const std::filesystem::path kFull = TELEWALK_SOURCE_DIR "/config/walk.toml";

WalkSummary walk(const std::filesystem::path& config, const std::filesystem::path& robot) {
  WalkRunOptions opt;
  // The bounds below were measured with the robot waiting for the controller; time-true runs are
  // tested in time_true_walk_test.cpp (issue 30).
  opt.timing_override = "ideal";
  opt.config = config;
  opt.robot = robot;
  const WalkSummary s = runWalk(opt);
  std::printf("%s on %s: fell %d, final error %.3f m / %.1f deg, %d steps, QP failures %ld in %ld, CoM height %.3f m\n",
              s.robot.c_str(), config.filename().c_str(), s.fell, s.final_position_error_m, s.final_yaw_error_deg,
              s.steps, s.qp_failures, s.qp_solves, s.com_height_m);
  return s;
}

// Measured 2026-12-21 (issue 29: the bound was 0.1 m for every walk): the short walks 0.018 m, the
// iCub's full walk 0.096 m. Bounds: 0.05 m for a short walk (2.8x), 0.13 m for the full walk (1.35x).
constexpr double kShortWalkMaxError_m = 0.05, kFullWalkMaxError_m = 0.13;

void expectWalked(const WalkSummary& s, int min_steps, double max_error_m) {
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s;
  EXPECT_TRUE(s.scenario_completed);
  EXPECT_LT(s.final_position_error_m, max_error_m);
  EXPECT_LT(s.final_yaw_error_deg, 10.0);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_GE(s.steps, min_steps);
}

TEST(AnyRobot, MeshOnlyIcubWalksOnItsDeclaredSoles) {
  // The realistic variant has no primitive collision at all: without [contact] it cannot stand.
  std::string t = testing::readAll(kIcub);
  t.replace(t.find("urdf = \"icub.urdf\""), 18, "urdf = \"" TELEWALK_REALISTIC_URDF "\"");
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_realistic_icub_robot_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  const WalkSummary s = walk(kShort, path);
  expectWalked(s, 6, kShortWalkMaxError_m);
  EXPECT_EQ(s.robot, "icub-2.5-telewalk");
  EXPECT_NEAR(s.com_height_m, 0.513, 0.005);
  std::filesystem::remove(path);
}

// `text` with the first `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

TEST(AnyRobot, OptionalChainsNoNeckFewerArmJointsWalk) {
  // The iCub with its neck and elbows locked (no neck joints, three joints per arm): it loads, the neck
  // task is off (and said so), and it walks with the same walk config.
  std::string t = testing::readAll(kIcub);
  t = replaced(t, "urdf = \"icub.urdf\"", "urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"");
  t = replaced(t, "\"l_shoulder_yaw\", \"l_elbow\",", "\"l_shoulder_yaw\",");
  t = replaced(t, "\"r_shoulder_yaw\", \"r_elbow\",", "\"r_shoulder_yaw\",");
  t = replaced(t, "  \"neck_pitch\", \"neck_roll\", \"neck_yaw\",\n", "");
  for (const char* home : {"l_elbow = 30.0\n", "r_elbow = 30.0\n", "neck_pitch = 0.0\n", "neck_roll = 0.0\n", "neck_yaw = 0.0\n"})
    t = replaced(t, std::string("\n") + home, "\n");  // their home entries
  t = replaced(t, "[joints.locked_deg]\n", "[joints.locked_deg]\nl_elbow = 30.0\nr_elbow = 30.0\nneck_pitch = 0.0\nneck_roll = 0.0\nneck_yaw = 0.0\n");
  t.erase(t.find("[joint_groups.elbows]"));          // the elbow and neck groups are the last two
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_icub_no_neck_robot_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  const auto check = testing::runTelewalk("model check " + path.string());
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("21 controlled joints"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("neck off (no joint group with role \"neck\")"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("hands on"), std::string::npos) << check.out;
  const WalkSummary s = walk(kShort, path);
  expectWalked(s, 6, kShortWalkMaxError_m);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("neck"), std::string::npos) << s.warnings[0];
  std::filesystem::remove(path);
}

TEST(AnyRobot, ErgoCubWalksTheShortWalkFromTheCommandLine) {
  const auto r = testing::runTelewalk("walk --config " + kShort.string() + " --robot " + kErgoCub.string() + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  ASSERT_TRUE(testing::isJsonObject(r.out)) << r.out;
  for (const char* key : {"\"fell\":false", "\"qp_failures\":0", "\"scenario_completed\":true",
                          "\"robot\":\"ergocub-class-telewalk\"", "placeholder effort limits"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  const auto e = r.out.find("\"final_position_error_m\":");
  ASSERT_NE(e, std::string::npos);
  EXPECT_LT(std::stod(r.out.substr(e + 25)), 0.1) << r.out;
}

// Issue 11's check (the same configs, only the robot swapped) on the ideal plant, with the shipped
// controller (sensor-driven base estimator, foot stabilizer). Before issue 29 this test ran a
// combination nothing ships (plan-pinned odometry, stabilizer off). Measured 2026-12-21: no fall,
// 39 steps, 0.094 m / 0.6 deg; bound 0.13 m (1.4x). With its own gait sizes (issue 27: 0.17 m wide,
// 0.167 m forward per step) measured 2026-12-25: 31 steps, 0.072 m / 0.6 deg; bounds kept.
TEST(AnyRobot, ErgoCubWalksTheFullScriptedWalk) {
  std::string t = testing::readAll(kFull);
  t = replaced(t, "profile = \"realistic\"", "profile = \"ideal\"    ");
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_walk_ideal_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  const WalkSummary s = walk(path, kErgoCub);
  std::filesystem::remove(path);
  EXPECT_EQ(s.plant_profile, "ideal");
  EXPECT_EQ(s.base_estimator, "imu-kinematics");
  expectWalked(s, 28, 0.13);
}

// Issue 14: the shipped full walk (realistic plant, sensor-driven estimator) with the foot stabilizer.
// Measured 2026-12-21: no fall, 39 steps, 0.111 m / 0.9 deg (0.110 m when written), above the iCub's
// full-walk figure: this bound was 0.15 m (1.35x). With its own gait sizes (issue 27) measured
// 2026-12-25: 31 steps, 0.091 m / 1.1 deg, now inside the iCub's full-walk bound, which it gets.
TEST(AnyRobot, ErgoCubWalksTheFullScriptedWalkOnTheRealisticPlant) {
  const WalkSummary s = walk(kFull, kErgoCub);
  EXPECT_EQ(s.plant_profile, "realistic");
  expectWalked(s, 28, kFullWalkMaxError_m);
}

TEST(AnyRobot, IcubWalksTheFullScriptedWalk) {
  const WalkSummary s = walk(kFull, kIcub);
  expectWalked(s, 35, kFullWalkMaxError_m);
  // Issue 14's target for the full walk under the realistic profile (measured 1.2 cm max; 5.6 cm before
  // the estimator's load anchor).
  EXPECT_EQ(s.plant_profile, "realistic");
  EXPECT_LT(s.estimate_drift_max_m, 0.03);
  EXPECT_GT(s.foot_slip_path_m, 0.0);  // ground truth reported
}

// Issue 27: the third robot (36 kg, 1.3 m, 6 cm wide feet, no neck, knees flexing positive, no sole
// frames in its URDF: the robot TOML declares them as offsets) walks the shipped configs, only the robot
// swapped, on the realistic plant with the active-set solver and its derived gait sizes. Measured
// 2026-12-25: walk_short 0.004 m, 6 steps; walk.toml 0.018 m, 35 steps (0.12 m before the scenario's
// goals were sent in the world frame); 0 QP failures. Bounds: the 0.1 m.
TEST(AnyRobot, KestrelWalksTheShortAndTheFullWalk) {
  for (const auto& [config, min_steps] : {std::pair{kShort, 5}, std::pair{kFull, 30}}) {
    const WalkSummary s = walk(config, kKestrel);
    EXPECT_EQ(s.robot, "kestrel-1.3-telewalk");
    EXPECT_EQ(s.plant_profile, "realistic");
    EXPECT_EQ(s.solver, "active-set");
    expectWalked(s, min_steps, 0.1);
  }
}

// Issue 27: sole frames declared as offsets from the ankle links walk as sole links added to the URDF
// at the same place (the generator's --with-sole-links): final poses within 1 mm (measured: identical).
TEST(AnyRobot, OffsetSoleFramesWalkAsSoleLinksInTheUrdf) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_kestrel_links_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto urdf = dir / "kestrel_sole_links.urdf";
  const std::string generate = "/usr/bin/python3 " TELEWALK_SOURCE_DIR "/models/kestrel/generate_kestrel_urdf.py --with-sole-links " +
                               urdf.string() + " > /dev/null";
  ASSERT_EQ(std::system(generate.c_str()), 0);
  std::string t = testing::readAll(kKestrel);
  t = replaced(t, "urdf = \"kestrel.urdf\"", "urdf = \"" + urdf.string() + "\"");
  const auto declaration = [&](const std::string& key) {
    const auto a = t.find("\n" + key + " = {") + 1;
    return t.substr(a, t.find('\n', a) - a);
  };
  t = replaced(t, declaration("left_sole"), "left_sole = \"left_sole\"");
  t = replaced(t, declaration("right_sole"), "right_sole = \"right_sole\"");
  const auto links_toml = dir / "robot.toml";
  std::ofstream(links_toml) << t;
  const WalkSummary with_offsets = walk(kShort, kKestrel), with_links = walk(kShort, links_toml);
  expectWalked(with_offsets, 5, 0.1);
  expectWalked(with_links, 5, 0.1);
  EXPECT_LT((with_offsets.final_true_base_W - with_links.final_true_base_W).norm(), 1e-3);
  EXPECT_LT((with_offsets.final_mid_feet_W.head<2>() - with_links.final_mid_feet_W.head<2>()).norm(), 1e-3);
  EXPECT_LT(std::abs(with_offsets.final_mid_feet_W.z() - with_links.final_mid_feet_W.z()), 1e-3);
  EXPECT_EQ(with_offsets.steps, with_links.steps);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace telewalk::runtime
