// The controller and the simulated robot in separate processes over the robot protocol: a walk that
// completes, a robot that disappears mid-walk (the controller holds, then ends with "robot lost"),
// and a controller killed mid-walk (the plant sees the loss and its servos hold the last references).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "apps/cli_support.hpp"
#include "../support/free_port.hpp"

namespace telewalk::runtime {
namespace {

const std::string kBin = TELEWALK_BINARY_DIR "/bin/telewalk";
const std::string kShort = TELEWALK_SOURCE_DIR "/config/walk_short.toml";

/// A value of a JSON object by a dotted path, read by python3 (the summaries are JSON).
std::string jsonField(const std::string& json, const std::string& path) {
  const auto p = std::filesystem::temp_directory_path() / ("tw_pb_" + std::to_string(::getpid()) + ".json");
  std::ofstream(p) << json;
  const std::string cmd = "/usr/bin/python3 -c 'import json,sys\nd=json.load(open(sys.argv[1]))\nfor k in sys.argv[2].split(\".\"): d=d[k]\nprint(json.dumps(d))' " +
                          p.string() + " " + path;
  std::string out;
  if (FILE* f = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    ::pclose(f);
  }
  std::filesystem::remove(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

/// Starts `telewalk args` in the background, stdout to `out`; returns its pid.
pid_t spawn(const std::string& args, const std::filesystem::path& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(out.c_str(), "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl("/bin/sh", "sh", "-c", ("exec " + kBin + " " + args).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::filesystem::path tmp(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

// walk_short against `telewalk plant --serve` (with `plant_args`) in another process: the walk's and the
// plant's JSON summaries, after the checks every engine must pass (no fall, completed, near the goal,
// nothing refused, the plant ends on its own once the controller is gone).
struct AcrossTheProtocol {
  std::string walk, plant;
};
AcrossTheProtocol walkShortAgainstAServer(const std::string& plant_args, const std::string& name) {
  const std::string robot_address = testing::freeLoopbackAddress();  // P and P + 1, free now
  const auto plant_out = tmp(name);
  const pid_t plant = spawn("plant --serve " + robot_address + " --config " + kShort + plant_args + " --json", plant_out);
  const auto r = testing::runTelewalk("walk --config " + kShort + " --connect " + robot_address + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(jsonField(r.out, "fell"), "false");
  EXPECT_EQ(jsonField(r.out, "scenario_completed"), "true");
  EXPECT_LT(std::stod(jsonField(r.out, "final_position_error_m")), 0.05);
  EXPECT_EQ(jsonField(r.out, "robot_link.lost"), "false");
  EXPECT_EQ(jsonField(r.out, "robot_link.refused_messages"), "0");
  EXPECT_GT(std::stod(jsonField(r.out, "robot_link.measurement_to_reference_ms.p50")), 0);
  // The plant ends on its own once the controller is gone (idle exit), having seen that loss.
  EXPECT_EQ(waitExit(plant), 0);
  AcrossTheProtocol out{r.out, testing::readAll(plant_out)};
  EXPECT_EQ(jsonField(out.plant, "controller_seen"), "true");
  EXPECT_EQ(jsonField(out.plant, "fell"), "false");
  std::filesystem::remove(plant_out);
  return out;
}

// Issue 25: the MuJoCo robot served over the protocol, the same controller in another process; about
// 10 s (the plant keeps the wall clock). Measured 2026-12-21: final error 0.024 m (in-process 0.023 m).
TEST(ProcessBoundary, TheShortWalkAcrossTheRobotProtocolOnMujoco) {
  const AcrossTheProtocol run = walkShortAgainstAServer(" --engine mujoco", "plant_mujoco.json");
  EXPECT_EQ(jsonField(run.plant, "engine"), "\"mujoco\"");
}

TEST(ProcessBoundary, TheShortWalkAcrossTheRobotProtocol) {
  const AcrossTheProtocol run = walkShortAgainstAServer("", "plant_ok.json");
  const std::string& p = run.plant;
  // One loss at least: the controller's exit. More when a loaded machine stalls either side past
  // 0.08 s (reported, not a failure: the run goes on). Measured 2026-12-21 beside the ASan build
  // (two cores busy): 1 loss, 832 of 934 cycles answered (the plant serves before the controller
  // starts and after it ends), 10 late. The bounds stay as loosened before (were == 1 and > 700), for
  // that reason: two real-time processes on a shared machine (label timing, run serially).
  EXPECT_GE(std::stol(jsonField(p, "controller_losses")), 1);
  EXPECT_GT(std::stol(jsonField(p, "answered")), std::stol(jsonField(p, "cycles")) / 2);
  // The robot's late-reference count travels with each measurement (protocol v2): the controller saw
  // it up to its last measurement; the plant counted on until it saw the controller gone (0.08 s).
  const long late_seen = std::stol(jsonField(run.walk, "robot_link.robot_late_cycles"));
  const long late_counted = std::stol(jsonField(p, "missed"));
  EXPECT_LE(late_seen, late_counted);
  EXPECT_LE(late_counted - late_seen, 30) << "seen " << late_seen << ", counted " << late_counted;
}

TEST(ProcessBoundary, ARobotThatDisappearsIsLostAndTheRunEnds) {
  const std::string robot_address = testing::freeLoopbackAddress();  // P and P + 1, free now
  const auto plant_out = tmp("plant_gone.json");
  // The robot serves for 3 s of wall time, then its process ends mid-walk.
  const pid_t plant = spawn("plant --serve " + robot_address + " --config " + kShort + " --duration 3 --json", plant_out);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = testing::runTelewalk("walk --config " + kShort + " --connect " + robot_address + " --json");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(jsonField(r.out, "robot_link.lost"), "true");
  EXPECT_EQ(jsonField(r.out, "scenario_completed"), "false");
  EXPECT_GE(std::stol(jsonField(r.out, "robot_link.losses")), 1);
  EXPECT_LT(wall, 15.0);  // it gave up (give_up_s = 1 s after the loss), it did not hang
  waitExit(plant);
  std::filesystem::remove(plant_out);
}

TEST(ProcessBoundary, AKilledControllerIsSeenByThePlantWhichHolds) {
  const std::string robot_address = testing::freeLoopbackAddress();  // P and P + 1, free now
  const auto plant_out = tmp("plant_orphan.json"), walk_out = tmp("walk_killed.json");
  const pid_t plant = spawn("plant --serve " + robot_address + " --config " + kShort + " --json", plant_out);
  const pid_t walk = spawn("walk --config " + kShort + " --connect " + robot_address + " --json", walk_out);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ::kill(walk, SIGKILL);
  waitExit(walk);
  EXPECT_EQ(waitExit(plant), 0);
  const std::string p = testing::readAll(plant_out);
  EXPECT_EQ(jsonField(p, "controller_seen"), "true");
  EXPECT_GE(std::stol(jsonField(p, "controller_losses")), 1);
  EXPECT_GT(std::stol(jsonField(p, "cycles")), 50);
  std::filesystem::remove(plant_out);
  std::filesystem::remove(walk_out);
}

TEST(ProcessBoundary, TheTeleoperatedControllerAgainstARobotServer) {
  const std::string operator_address = testing::freeLoopbackAddress();
  const std::string robot_address = testing::freeLoopbackAddress();  // P and P + 1, free now
  const std::string teleop = TELEWALK_SOURCE_DIR "/config/teleop_short.toml";
  const auto plant_out = tmp("plant_teleop.json");
  const pid_t plant = spawn("plant --serve " + robot_address + " --config " + teleop + " --json", plant_out);
  // No operator: the robot stands for 2 s, then ends; the link to the robot must hold throughout.
  const auto r = testing::runTelewalk("robot --no-sim --connect " + robot_address + " --config " + teleop +
                                      " --address " + operator_address + " --duration 2 --realtime --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(jsonField(r.out, "walk.fell"), "false");
  EXPECT_EQ(jsonField(r.out, "walk.robot_link.lost"), "false");  // it never had to give up
  EXPECT_NE(jsonField(r.out, "walk.realtime_settings").find("mlockall"), std::string::npos) << r.out;
  EXPECT_GT(std::stol(jsonField(r.out, "walk.cycles")), 100);
  EXPECT_EQ(waitExit(plant), 0);
  EXPECT_GE(std::stol(jsonField(testing::readAll(plant_out), "controller_losses")), 1);
  std::filesystem::remove(plant_out);
}

TEST(ProcessBoundary, NoRobotAndBadAddressesAreClearErrors) {
  const std::string robot_address = testing::freeLoopbackAddress();  // P and P + 1, free now
  auto r = testing::runTelewalk("walk --config " + kShort + " --connect ipc:///tmp/nowhere");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tcp://host:port"), std::string::npos) << r.err;
  r = testing::runTelewalk("plant --serve " + robot_address + " --config " + kShort + " --wait 0.3 --json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(jsonField(r.out, "controller_seen"), "false");
}

}  // namespace
}  // namespace telewalk::runtime
