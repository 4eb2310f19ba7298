// Issue 13 through the tool: bad input ends with exit code 2 and a message naming the file, the line,
// the key and the accepted range, before any work; a gate that compared nothing refuses. The inputs
// are written here (configs derived from the shipped ones, QPs by writeMarosMeszaros).
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <regex>
#include <unistd.h>

#include "cli_support.hpp"
#include "../support/free_port.hpp"
#include "solvers/maros_meszaros.hpp"

namespace {

namespace fs = std::filesystem;
using telewalk::testing::readAll;
using telewalk::testing::runTelewalk;

class InputGuarantees : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = telewalk::testing::freshTestFolder("telewalk_input_guarantees_");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // config/walk_short.toml with `from` replaced by `to`, its robot given by absolute path.
  fs::path walkConfig(const std::string& from, const std::string& to) {
    std::string text = readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
    auto replace = [&](const std::string& a, const std::string& b) {
      const auto pos = text.find(a);
      EXPECT_NE(pos, std::string::npos) << a;
      if (pos != std::string::npos) text.replace(pos, a.size(), b);
    };
    replace("\"../models/icub/robot.toml\"", "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
    if (!from.empty()) replace(from, to);
    const fs::path p = dir_ / "walk.toml";
    std::ofstream(p) << text;
    return p;
  }
  // Expects exit code 2 and every part in stderr.
  void expectBadInput(const std::string& args, std::initializer_list<std::string> parts) {
    const auto r = runTelewalk(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err << r.out;
    for (const auto& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << args << ": " << p << "\n" << r.err;
  }
  static telewalk::qp::QpProblem fourVariables() {
    telewalk::qp::QpProblem p;
    p.resize(4, 1);
    p.H.setIdentity();
    p.g.setConstant(-1);
    p.A.setOnes();
    p.lbA << -1;
    p.ubA << 1;
    p.lb.setConstant(-telewalk::qp::kInfinity);
    p.ub.setConstant(telewalk::qp::kInfinity);
    return p;
  }
  fs::path dir_;
};

TEST_F(InputGuarantees, WalkConfigRangesAreCheckedAtLoad) {
  // Each used to hang, fall or end in "vector::reserve" / bad_alloc (exit 1).
  const std::string file = (dir_ / "walk.toml").string();
  // Servo stiffness: a group's own kp in the robot TOML, and the default of joints whose group sets
  // none ([sim], scaled by m g h_com), each against 4 I / max_step_s^2 of the joint it drives.
  auto robotWith = [&](const std::string& from, const std::string& to) {
    std::string robot = readAll(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
    const auto pos = robot.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) robot.replace(pos, from.size(), to);
    const auto urdf = robot.find("urdf = \"");
    EXPECT_NE(urdf, std::string::npos);
    robot.insert(urdf + 8, TELEWALK_SOURCE_DIR "/models/icub/");
    const fs::path robot_toml = dir_ / "robot.toml";
    std::ofstream(robot_toml) << robot;
    return robot_toml;
  };
  const fs::path stiff = robotWith("servo_kp = 1500.0", "servo_kp = 1e6");  // within (0, 1e6], not stable
  expectBadInput("walk --config " + walkConfig("", "").string() + " --robot " + stiff.string(),
                 {stiff.string(), "joint_groups.legs.servo_kp", "expected a value in (0, ", "4 I / max_step_s^2"});
  const fs::path defaulted = robotWith("servo_kp = 1500.0\nservo_kd = 15.0\n", "");  // the legs get the default
  expectBadInput("walk --config " +
                     walkConfig("max_step_s = 0.002", "max_step_s = 0.002\nservo_default_stiffness = 1000.0").string() +
                     " --robot " + defaulted.string(),
                 {file + ":", "sim.servo_default_stiffness", "expected a value in (0, ", "4 I / max_step_s^2"});
  expectBadInput("walk --config " + walkConfig("swing_height = 0.02", "swing_height = 5").string(),
                 {file + ":", "feet.swing_height", "in (0, 1]"});
  expectBadInput("walk --config " + walkConfig("swing_height = 0.02", "swing_height = 0.5").string(),
                 {"feet.swing_height", "a quarter of dcm.com_height"});
  expectBadInput("walk --config " + walkConfig("control_period_s = 0.01", "control_period_s = 1e-300").string(),
                 {file + ":", "walking.control_period_s", "[0.0001, 0.1]"});
  expectBadInput("walk --config " + walkConfig("integration_step_s = 0.01", "integration_step_s = 1e-8").string(),
                 {"planner.integration_step_s", "[0.001, 0.1]"});
  expectBadInput("walk --config " + walkConfig("unicycle_gain = 10.0", "unicycle_gain = 200.0").string(),
                 {"planner.integration_step_s", "x unicycle_gain must be < 1"});
}

TEST_F(InputGuarantees, DescriptionPathsAreCheckedAtTheirKey) {
  const std::string file = (dir_ / "walk.toml").string();
  expectBadInput("walk --config " + walkConfig("/models/icub/robot.toml\"", "/models/icub\"").string(),
                 {file + ":5:", "robot.description", "is a folder"});
  expectBadInput("walk --config " + walkConfig("/models/icub/robot.toml\"", "/models/icub/nope.toml\"").string(),
                 {file + ":5:", "robot.description", "no such file"});
}

TEST_F(InputGuarantees, ModelCheckRefusesAMasslessRobot) {
  // All masses 0 used to pass `model check` (mass 0) and hang the walk.
  const std::string urdf = std::regex_replace(readAll(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf"),
                                              std::regex("<mass value=\"[^\"]*\""), "<mass value=\"0\"");
  ASSERT_EQ(urdf.find("<mass value=\"0.") , std::string::npos);
  std::ofstream(dir_ / "icub.urdf") << urdf;
  fs::copy_file(TELEWALK_SOURCE_DIR "/models/icub/robot.toml", dir_ / "robot.toml");
  expectBadInput("model check " + (dir_ / "robot.toml").string(),
                 {(dir_ / "robot.toml").string() + ":", "robot.urdf", (dir_ / "icub.urdf").string() + ":",
                  "mass 0 kg is outside (0, 10000] kg"});
}

TEST_F(InputGuarantees, QpSolveRefusesNanBoundsAndTooLargeProblemsAndSolvesAnEmptyOne) {
  auto p = fourVariables();
  p.lb(2) = std::numeric_limits<double>::quiet_NaN();
  p.ub(2) = 1;
  telewalk::qp::writeMarosMeszaros((dir_ / "nan.mat").string(), p);
  for (const char* solver : {"active-set", "ceres", "ipopt", "nlopt-slsqp"})
    expectBadInput("qp solve " + (dir_ / "nan.mat").string() + " --solver " + solver, {"nan.mat", "field l", "NaN"});
  telewalk::qp::writeMarosMeszaros((dir_ / "four.mat").string(), fourVariables());
  expectBadInput("qp solve " + (dir_ / "four.mat").string() + " --max-dense 19",
                 {"four.mat", "too large for the dense solvers: n = 4, m = 1", "more than the 19"});
  telewalk::qp::QpProblem empty;
  empty.resize(0, 0);
  telewalk::qp::writeMarosMeszaros((dir_ / "empty.mat").string(), empty);
  for (const char* solver : {"active-set", "ceres", "ipopt", "nlopt-slsqp"}) {
    const auto r = runTelewalk("qp solve " + (dir_ / "empty.mat").string() + " --solver " + solver);
    EXPECT_EQ(r.exit_code, 0) << solver << r.err;  // Ceres aborted (exit 134)
    EXPECT_NE(r.out.find("status:      solved"), std::string::npos) << solver << r.out;
  }
}

TEST_F(InputGuarantees, OutputFoldersAreCheckedBeforeTheWork) {
  std::ofstream(dir_ / "file") << "x";
  fs::create_directories(dir_ / "qps");
  telewalk::qp::writeMarosMeszaros((dir_ / "qps" / "four.mat").string(), fourVariables());
  const std::string blocked = (dir_ / "file" / "report").string();
  expectBadInput("bench solvers --problems " + (dir_ / "qps").string() + " --report " + blocked,
                 {"--report", blocked, "is not a folder"});
  expectBadInput("bench solvers --problems " + (dir_ / "qps").string() + " --limit -1", {"whole number >= 0"});
  // deploy: refused before recording or loading anything (no "recording" line).
  const auto r = runTelewalk("deploy --solver active-set --robot " TELEWALK_SOURCE_DIR "/models/icub/robot.toml --out " +
                             blocked);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out " + blocked), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("recording"), std::string::npos) << r.err;
}

TEST_F(InputGuarantees, DeployGateThatComparedNothingRefuses) {
  fs::create_directories(dir_ / "qps");
  telewalk::qp::writeMarosMeszaros((dir_ / "qps" / "four.mat").string(), fourVariables());
  std::ofstream(dir_ / "deploy.toml") << "walk_config = \"" TELEWALK_SOURCE_DIR "/config/walk_short.toml\"\n"
                                      << "[timing]\ncycles = 100\n";
  const auto r = runTelewalk("deploy --solver active-set --robot " TELEWALK_SOURCE_DIR "/models/icub/robot.toml --out " +
                             (dir_ / "out").string() + " --config " + (dir_ / "deploy.toml").string() + " --problems " +
                             (dir_ / "qps").string());
  EXPECT_EQ(r.exit_code, 1) << r.err << r.out;
  EXPECT_NE(r.err.find("REFUSED"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("compared nothing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "controller.toml"));
}

}  // namespace

// Issue 23 (second round), through the tool: each of these crashed, hung, was blamed on another key or
// named no file. All are refused at load, before the walk.
TEST_F(InputGuarantees, InfinityAndWrongKeysAreRefusedAtTheirKey) {
  const std::string file = (dir_ / "walk.toml").string();
  // The line of the first `com_kp = 1.0` (in [whole_body_qp]) of the shipped file, counted here.
  const std::string shipped = readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  const auto com_kp_line = 1 + std::count(shipped.begin(), shipped.begin() + static_cast<long>(shipped.find("com_kp = 1.0")), '\n');
  expectBadInput("walk --config " + walkConfig("com_kp = 1.0", "com_kp = inf").string(),
                 {file + ":" + std::to_string(com_kp_line) + ":", "whole_body_qp.com_kp", "expected a finite number"});
  expectBadInput("walk --config " + walkConfig("gravity = 9.81", "gravity = inf").string(),
                 {file + ":", "dcm.gravity", "expected a finite number"});
  expectBadInput("walk --config " + walkConfig("gravity = 9.81", "gravity = 1e308").string(), {file + ":", "dcm.gravity"});
  // A push on a link the robot does not have: found when the plant is built, reported at the key's line.
  expectBadInput("walk --config " +
                     walkConfig("[runtime]  ", "[plant.pushes.p]\ntime_s = 1.0\nimpulse_ns = 1.0\nbody = \"no_such_link\"\n\n[runtime]  ")
                         .string(),
                 {file + ":", "plant.pushes.p.body", "'no_such_link' is not a link"});
  // The nominal ZMP of the walk config outside the feet's ZMP boxes: every QP would fail.
  expectBadInput("walk --config " + walkConfig("gravity = 9.81", "gravity = 9.81\nzmp_offset = [0.4, 0.0]").string(),
                 {file + ":", "dcm.zmp_offset", "outside the left foot's ZMP box"});
}

TEST_F(InputGuarantees, ServoDampingAboveTheIntegratorBoundIsRefused) {
  // servo_kd = 1e5 (inside its range) hung the walk: the explicit-step bound on the damping.
  std::string robot = readAll(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  robot.replace(robot.find("servo_kd = 15.0"), 15, "servo_kd = 100000");
  robot.insert(robot.find("urdf = \"") + 8, TELEWALK_SOURCE_DIR "/models/icub/");
  const fs::path robot_toml = dir_ / "robot.toml";
  std::ofstream(robot_toml) << robot;
  expectBadInput("walk --config " + walkConfig("", "").string() + " --robot " + robot_toml.string(),
                 {robot_toml.string() + ":", "joint_groups.legs.servo_kd", "2 I / h + kp h / 2"});
}

TEST_F(InputGuarantees, BadOffsetFramesAndGroupLimitsAreBlamedAtTheirKeys) {
  // Issue 27: frames as offsets from a link, and per-group limits, in a robot TOML a user writes.
  const std::string shipped = readAll(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const fs::path robot_toml = dir_ / "robot.toml";
  auto expectRobot = [&](const std::string& from, const std::string& to, std::initializer_list<std::string> parts) {
    std::string robot = shipped;
    robot.insert(robot.find("urdf = \"") + 8, TELEWALK_SOURCE_DIR "/models/icub/");
    robot.replace(robot.find(from), from.size(), to);
    std::ofstream(robot_toml) << robot;
    expectBadInput("model check " + robot_toml.string(), parts);
    expectBadInput("walk --config " + walkConfig("", "").string() + " --robot " + robot_toml.string(), parts);
  };
  const std::string sole = "left_sole = \"l_sole\"";
  expectRobot(sole, "left_sole = { link = \"l_ankle_3\", xyz = [0.0, 0.0, -0.06] }",
              {robot_toml.string() + ":", "frames.left_sole.link", "no link named 'l_ankle_3'"});
  expectRobot(sole, "left_sole = { link = \"l_foot\", xyz = [0.0, 0.0, nan] }",
              {robot_toml.string() + ":", "frames.left_sole.xyz[2]", "finite"});
  expectRobot("role = \"neck\"", "role = \"neck\"\nvelocity_limit_radps = 0.0",
              {robot_toml.string() + ":", "joint_groups.neck.velocity_limit_radps", "expected a value in"});
  expectRobot("role = \"neck\"", "role = \"neck\"\neffort_limit_nm = -2.0",
              {robot_toml.string() + ":", "joint_groups.neck.effort_limit_nm", "expected a value in"});
  // A joint in two groups (with different limits): the second group is blamed.
  expectRobot("joints = [\"neck_pitch\", \"neck_roll\", \"neck_yaw\"]",
              "joints = [\"neck_pitch\", \"neck_roll\", \"neck_yaw\", \"l_elbow\"]\neffort_limit_nm = 3.0",
              {robot_toml.string() + ":", "joint_groups.neck.joints", "already in group 'elbows'"});
}

TEST_F(InputGuarantees, UnwritableOutputsAreRefusedBeforeTheWork) {
  const std::string missing = (dir_ / "no_such_folder").string();
  expectBadInput("walk --config " + walkConfig("", "").string() + " --log " + missing + "/run.mat",
                 {"--log", "does not exist"});
  expectBadInput("walk --config " + walkConfig("", "").string() + " --log " + dir_.string(), {"--log", "is a folder"});
  expectBadInput("walk --config " + walkConfig("", "").string() + " --record-qp /dev/null/qp", {"--record-qp"});
  expectBadInput("keygen --force --out /dev/full", {"--out", "not a regular file"});
  expectBadInput("keygen --out " + missing + "/k.key", {"--out", "does not exist"});
  EXPECT_FALSE(fs::exists(missing));
}

TEST_F(InputGuarantees, KeysAndViewOptionsAreChecked) {
  expectBadInput("operator --server-key garbage --duration 0.1", {"--server-key", "40 Z85 characters"});
  expectBadInput("operator --server-key " + std::string(40, ',') + " --duration 0.1", {"--server-key", "Z85"});
  expectBadInput("view --replay " + (dir_ / "any.mat").string() + " --duration -1", {"--duration", ">= 0"});
}

// Issue 23, values that were silently changed or never used: a port beyond 65535 printed as a URL, a
// planning lead below two periods raised without a word, a push after the run's end never applied.
TEST_F(InputGuarantees, ValuesAreUsedAsGivenOrSaidNotUsed) {
  expectBadInput("view --replay " + (dir_ / "any.mat").string() + " --port 70000", {"--port", "70000"});
  expectBadInput("walk --config " + walkConfig("", "").string() + " --view 70000", {"--view", "70000"});
  const std::string file = (dir_ / "walk.toml").string();
  expectBadInput("walk --config " + walkConfig("planning_lead_s = 0.02", "planning_lead_s = 0.005").string(),
                 {file + ":", "runtime.planning_lead_s", "at least two control periods"});
  const auto r = runTelewalk("walk --json --config " +
                             walkConfig("max_duration_s = 20.0", "max_duration_s = 0.3\n[plant.pushes.late]\ntime_s = 100.0\n"
                                                                 "impulse_ns = 1.0")
                                 .string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("push 'late' (from 100 s) was never applied: the run ended at 0.3"), std::string::npos)
      << r.out;  // model check --config accepted a walk config that walk refuses (here: an unknown table, a bad [sim] value).
  expectBadInput("model check " TELEWALK_SOURCE_DIR "/models/icub/robot.toml --config " TELEWALK_SOURCE_DIR
                 "/config/campaign.toml",
                 {"campaign.toml", "campaign"});
  expectBadInput("model check " TELEWALK_SOURCE_DIR "/models/icub/robot.toml --config " +
                     walkConfig("contact_damping_nspm = 1.5e3", "contact_damping_nspm = -1.0").string(),
                 {file + ":", "sim.contact_damping_nspm"});
}

// Issue 23: the links that command the robot. A robot-protocol server reachable from other hosts
// without keys is refused unless --insecure (and then its summary says so); authorized-keys files
// and client keys are checked before any work, at file:line.
TEST_F(InputGuarantees, LinkSecurityOptionsAreChecked) {
  const std::string walk = TELEWALK_SOURCE_DIR "/config/walk_short.toml";
  const std::string port = std::to_string(telewalk::testing::freeLoopbackPortPair());
  expectBadInput("plant --serve tcp://0.0.0.0:" + port + " --config " + walk + " --wait 0.2",
                 {"tcp://0.0.0.0:" + port, "reachable from other hosts", "--insecure"});
  expectBadInput("plant --serve tcp://*:" + port + " --config " + walk + " --wait 0.2", {"reachable from other hosts"});
  const auto r = runTelewalk("plant --serve tcp://0.0.0.0:" + port + " --config " + walk + " --wait 0.2 --insecure");
  EXPECT_EQ(r.exit_code, 3) << r.err;  // no controller came: served, insecurely, and said so
  EXPECT_NE(r.out.find("INSECURE: plain TCP on a non-loopback address"), std::string::npos) << r.out;
  ASSERT_EQ(runTelewalk("keygen --out " + (dir_ / "robot.keys").string()).exit_code, 0);
  ASSERT_EQ(runTelewalk("keygen --client --out " + (dir_ / "op.keys").string()).exit_code, 0);
  const std::string keys = " --key-file " + (dir_ / "robot.keys").string();
  const fs::path listed = dir_ / "authorized";
  std::ofstream(listed) << "# operators\n" << readAll(dir_ / "op.keys.pub") << "not-a-key\n";
  expectBadInput("plant --serve tcp://127.0.0.1:" + port + " --config " + walk + " --wait 0.2" + keys +
                     " --authorized-keys " + listed.string(),
                 {listed.string() + ":4:1", "not a CURVE public key"});
  expectBadInput("robot --sim --duration 0.1" + keys + " --authorized-keys " + listed.string(),
                 {listed.string() + ":4:1"});
  expectBadInput("robot --sim --duration 0.1 --authorized-keys " + (dir_ / "op.keys.pub").string(),
                 {"--authorized-keys needs --key-file"});
  // The operator link as the robot protocol: reachable from other hosts only with authorized keys, or
  // with --insecure said (and the summary then says INSECURE).
  expectBadInput("robot --sim --duration 0.1 --address tcp://0.0.0.0:" + port,
                 {"tcp://0.0.0.0:" + port, "reachable from other hosts", "--insecure"});
  expectBadInput("robot --sim --duration 0.1 --address tcp://*:" + port + keys, {"reachable from other hosts"});
  const auto insecure = runTelewalk("robot --sim --duration 0.3 --idle-exit 0.1 --address tcp://0.0.0.0:" + port +
                                    " --insecure --json");
  EXPECT_NE(insecure.out.find("INSECURE: plain TCP on a non-loopback address"), std::string::npos)
      << insecure.out << insecure.err;
  expectBadInput("plant --serve tcp://127.0.0.1:" + port + " --config " + walk + " --wait 0.2 --authorized-keys " +
                     (dir_ / "op.keys.pub").string(),
                 {"--authorized-keys needs --key-file"});
  expectBadInput("walk --config " + walk + " --connect tcp://127.0.0.1:" + port + " --connect-server-key garbage",
                 {"--connect-server-key", "40 Z85 characters"});
  expectBadInput("walk --config " + walk + " --connect-server-key " + std::string(40, 'a'), {"--connect ADDRESS"});
  expectBadInput("operator --duration 0.1 --key-file " + (dir_ / "op.keys").string(), {"--key-file needs --server-key"});
}
