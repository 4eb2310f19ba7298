// Two processes over loopback, as on the real set-up: `telewalk operator --source scripted` drives
// `telewalk robot --sim`. The robot follows without falling; when the operator is killed mid-walk the
// robot stops walking and stands.
// Each robot binds its address P and P + 1 (its state back to the operator), so the tests use odd ports.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cli_support.hpp"
#include "io/json_reader.hpp"
#include "../support/free_port.hpp"

namespace telewalk {
namespace {

const std::string kBin = TELEWALK_BINARY_DIR "/bin/telewalk";
const std::string kConfig = TELEWALK_SOURCE_DIR "/config/teleop_short.toml";

struct TwoProcessRun {
  int robot_exit = -1;
  std::string json;
};

// Starts the robot in the background, then runs `operator_cmd` (a shell fragment), then waits.
TwoProcessRun twoProcesses(const std::string& address, const std::string& operator_cmd) {
  const auto out = std::filesystem::temp_directory_path() / ("telewalk_teleop_" + std::to_string(std::hash<std::string>{}(address)) + ".json");
  const std::string script = "bash -c '" + kBin + " robot --sim --config " + kConfig + " --address " + address +
                             " --duration 60 --idle-exit 2 --json > " + out.string() + " & R=$!; sleep 0.5; " +
                             operator_cmd + "; wait $R; echo $? > " + out.string() + ".rc'";
  std::system(script.c_str());
  TwoProcessRun r;
  r.json = testing::readAll(out);
  const std::string rc = testing::readAll(out.string() + ".rc");
  r.robot_exit = rc.empty() ? -1 : std::stoi(rc);
  std::filesystem::remove(out);
  std::filesystem::remove(out.string() + ".rc");
  return r;
}

long number(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return -1;
  return std::stol(json.substr(p + key.size() + 3));
}

double decimal(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return -1;
  return std::stod(json.substr(p + key.size() + 3));
}

TEST(Teleop, ScriptedOperatorDrivesTheSimulatedRobot) {
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1 (robot state), free now
  const auto op_out = std::filesystem::temp_directory_path() / ("telewalk_operator_" + std::to_string(::getpid()) + ".json");
  const TwoProcessRun r = twoProcesses(address, kBin + " operator --config " + kConfig + " --address " + address +
                                                    " --json > " + op_out.string());
  // The operator knows what the robot accepted (the robot -> operator state channel).
  const std::string op = testing::readAll(op_out);
  std::filesystem::remove(op_out);
  ASSERT_TRUE(testing::isJsonObject(op)) << op;
  EXPECT_GT(number(op, "states"), 100) << op;
  EXPECT_EQ(number(op, "accepted"), number(r.json, "accepted")) << op << "\n" << r.json;
  EXPECT_NE(op.find("\"round_trip_ms\":{\"p50\":"), std::string::npos) << op;
  EXPECT_GT(number(r.json, "states_published"), 100) << r.json;
  EXPECT_EQ(r.robot_exit, 0) << r.json;
  ASSERT_TRUE(testing::isJsonObject(r.json)) << r.json;
  EXPECT_NE(r.json.find("\"fell\":false"), std::string::npos) << r.json;
  EXPECT_NE(r.json.find("\"scenario_completed\":true"), std::string::npos) << r.json;
  EXPECT_GT(number(r.json, "accepted"), 300) << r.json;
  EXPECT_EQ(number(r.json, "dropped"), 0) << r.json;
  EXPECT_GE(number(r.json, "steps"), 4) << r.json;
  EXPECT_NE(r.json.find("\"latency_ms\""), std::string::npos);
}

// Issue 29: the main job itself, `telewalk demo` (operator and robot processes, the README's first
// command), checked on its summary. Measured 2026-12-18 on this machine (idle, and under CI load): ended
// standing, 1620 of 1620 commands accepted, 27 steps / 0.95 m (0.70 m in an earlier run), latency p99
// 11-16 ms, heading error final 2.4-7.6 deg, RMS 30-37 deg, one link-timeout stop (the script's end), no
// deadline miss. Bounds: about 3x those, as the run is real time on a shared machine.
TEST(Teleop, TheMainJobDemoEndsStandingAndFollowedTheOperator) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_demo_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string address = testing::freeLoopbackAddress();
  const auto r = testing::runTelewalk("demo --json --address " + address + " --log " + (dir / "demo.mat").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const io::FlatJson j = io::FlatJson::parse(r.out);
  EXPECT_EQ(j.boolean("walk.fell"), false) << r.out;
  EXPECT_EQ(j.boolean("walk.scenario_completed"), true) << "ended standing\n" << r.out;
  EXPECT_EQ(j.string("walk.timing.mode"), "measured");
  EXPECT_LT(j.number("walk.timing.deadline_misses", -1), 10);
  EXPECT_GE(j.number("walk.timing.deadline_misses", -1), 0);
  EXPECT_EQ(j.number("walk.qp_failures", -1), 0);
  const double received = j.number("link.received", 0), accepted = j.number("link.accepted", 0);
  EXPECT_GT(received, 1500);  // 27 s of a 60 Hz script
  EXPECT_EQ(accepted, received);
  EXPECT_EQ(j.number("link.dropped", -1), 0);
  EXPECT_EQ(j.number("link.sessions", -1), 1);
  EXPECT_GT(j.number("walk.steps", 0), 15);
  EXPECT_GT(j.number("walk.distance_walked_m", 0), 0.5);
  EXPECT_LT(j.number("latency_ms.p99", 1e9), 50.0);
  EXPECT_GT(j.number("following.samples", 0), 1500);
  EXPECT_LT(std::abs(j.number("following.heading_error_final_deg", 1e9)), 20.0);
  EXPECT_LT(j.number("following.heading_error_rms_deg", 1e9), 60.0);
  EXPECT_EQ(j.number("link_timeouts", -1), 1);  // the operator's end, and nothing before
  EXPECT_EQ(j.boolean("emergency_stopped"), false);
  // The operator process's own summary, as the text output prints it (issue 28): what it published, what
  // the robot said it accepted, the command round trip.
  EXPECT_GE(j.number("operator.published", 0), received) << r.out;
  EXPECT_GT(j.number("operator.robot.accepted", 0), 0) << r.out;
  EXPECT_GT(j.number("operator.robot.round_trip_ms.p50", 0), 0) << r.out;
  EXPECT_GE(j.number("operator.robot.round_trip_ms.p99", 0), j.number("operator.robot.round_trip_ms.p50", 1e9)) << r.out;
  EXPECT_EQ(j.string("operator.telewalk_version"), j.string("telewalk_version")) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "demo.mat"));
  EXPECT_TRUE(std::filesystem::exists(dir / "demo_plots" / "hands_pose_F.png"));
  std::filesystem::remove_all(dir);
}

TEST(Teleop, KillingTheOperatorMidWalkStopsTheRobot) {
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1 (robot state), free now
  // The scripted operator starts walking at 2 s; kill it hard at 4.5 s.
  const TwoProcessRun r = twoProcesses(address, kBin + " operator --config " + kConfig + " --address " + address +
                                          " & O=$!; sleep 4.5; kill -9 $O");
  EXPECT_EQ(r.robot_exit, 0) << r.json;
  ASSERT_TRUE(testing::isJsonObject(r.json)) << r.json;
  EXPECT_NE(r.json.find("\"fell\":false"), std::string::npos) << r.json;
  EXPECT_GE(number(r.json, "link_timeouts"), 1) << r.json;
  // It was walking when the operator died (the script walks from 2 s, killed at 4.5 s): steps taken
  // and ground covered, else "stops the robot" would hold for a robot that never moved.
  EXPECT_GE(number(r.json, "steps"), 2) << r.json;
  EXPECT_GT(decimal(r.json, "distance_walked_m"), 0.05) << r.json;
  // It ended standing (the run ends only once the robot stands after the operator went silent).
  EXPECT_NE(r.json.find("\"scenario_completed\":true"), std::string::npos) << r.json;
}

TEST(Teleop, AnOperatorWithTheWrongKeyLearnsThatTheRobotNeverAnswered) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_keys_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_EQ(testing::runTelewalk("keygen --out " + (dir / "robot.keys").string()).exit_code, 0);
  ASSERT_EQ(testing::runTelewalk("keygen --out " + (dir / "other.keys").string()).exit_code, 0);
  // Z85 keys hold shell characters ($, &, <, ...): the shell reads the wrong key from a file.
  std::ifstream other(dir / "other.keys");
  std::string wrong_public;
  std::getline(other, wrong_public);
  std::ofstream(dir / "wrong.pub") << wrong_public;
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1 (robot state), free now
  const std::string script = "bash -c '" + kBin + " robot --sim --config " + kConfig + " --address " + address +
                             " --key-file " + (dir / "robot.keys").string() + " --duration 4 --json > " +
                             (dir / "robot.json").string() + " & R=$!; sleep 0.5; " + kBin + " operator --config " +
                             kConfig + " --address " + address + " --server-key \"$(cat " + (dir / "wrong.pub").string() + ")\"" +
                             " --duration 2 --json > " + (dir / "op.json").string() + "; echo $? > " +
                             (dir / "op.rc").string() + "; wait $R'";
  std::system(script.c_str());
  const std::string op = testing::readAll(dir / "op.json");
  EXPECT_EQ(testing::readAll(dir / "op.rc"), "1\n") << op;
  EXPECT_EQ(number(op, "states"), 0) << op;
  EXPECT_GT(number(op, "published"), 50) << op;
  EXPECT_EQ(number(testing::readAll(dir / "robot.json"), "accepted"), 0);
  std::filesystem::remove_all(dir);
}

// Issue 30: with the operator on simulated time (`demo --operator-clock sim`, what campaign jobs use)
// the robot receives every sample of the script, however slow the machine: the count is the script's,
// not what a real-time operator managed to send while the plant lagged behind.
TEST(Teleop, AnOperatorOnSimulatedTimeCoversTheWholeScript) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_simclock_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string text = testing::readAll(kConfig);
  const auto robot = text.find("\"../models/icub/robot.toml\"");
  ASSERT_NE(robot, std::string::npos);
  text.replace(robot, 27, "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  // A 4 s script at 60 Hz: samples at k / 60 s for k = 0..240.
  const auto op = text.find("[operator]");
  ASSERT_NE(op, std::string::npos);
  const auto after = text.find("\n[", op + 1);  // the table after [operator], if any
  text = text.substr(0, op) + "[operator]\nrate_hz = 60.0\nstand_s = 1.0\nwalk_speed_mps = 0.15\nwalk_s = 1.5\n"
         "turn_deg = 20.0\nturn_s = 1.0\nsecond_walk_s = 0.0\nend_stand_s = 0.5\nseed = 1\n" +
         (after == std::string::npos ? std::string() : text.substr(after + 1));
  std::ofstream(dir / "teleop.toml") << text;
  const testing::CliResult r =
      testing::runTelewalk("demo --config " + (dir / "teleop.toml").string() + " --address " + testing::freeLoopbackAddress() +
                           " --operator-clock sim --log " + (dir / "demo.mat").string() + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(testing::isJsonObject(r.out)) << r.out;
  EXPECT_EQ(number(r.out, "accepted"), 241) << r.out;
  EXPECT_EQ(number(r.out, "dropped"), 0) << r.out;
  EXPECT_EQ(number(r.out, "sessions"), 1) << r.out;
  // The link went silent when the script ended: one timeout stop, then it stood and the run ended.
  EXPECT_EQ(number(r.out, "link_timeouts"), 1) << r.out;
  EXPECT_NE(r.out.find("\"scenario_completed\":true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"fell\":false"), std::string::npos) << r.out;
  const testing::CliResult bad = testing::runTelewalk("demo --config " + (dir / "teleop.toml").string() +
                                                       " --operator-clock robot --json");
  EXPECT_NE(bad.exit_code, 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace telewalk
