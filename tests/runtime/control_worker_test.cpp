// The robot computer's two-thread arrangement (issue 16): replanning and the DCM MPC on a
// runtime::ControlWorker beside the loop: it stops cleanly, takes its CPU, its table is validated.
// The paced walk on the worker is in control_worker_paced_test.cpp (label timing).
#include "runtime/control_worker.hpp"
#include "runtime/run_recorder.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <tuple>
#include <vector>
#include <thread>

#include "io/config.hpp"
#include "solvers/registry.hpp"

namespace telewalk::runtime {
namespace {

// The robot at its home posture, half its weight on each foot.
io::RobotMeasurement standingAtHome(const model::RobotDescription& robot) {
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  m.left_foot_wrench << 0, 0, 160, 0, 0, 0;
  m.right_foot_wrench = m.left_foot_wrench;
  return m;
}

TEST(ControlWorker, StopsCleanlyAndReportsItsSettings) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
  control::WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  const io::RobotMeasurement m = standingAtHome(robot);
  ctl.reset(m);
  {
    ControlWorker idle(ctl);  // nothing to do: it sleeps on the doorbell and must still stop
    EXPECT_EQ(idle.realtimeSummary(), "off");
    EXPECT_EQ(idle.jobs(), 0);
  }
  ControlWorkerOptions pinned;
  pinned.apply_thread_settings = true;
  pinned.thread_settings = {false, 70, currentAffinity().front(), false};  // pinning only
  ControlWorker worker(ctl, pinned);
  EXPECT_NE(worker.realtimeSummary().find("CPU"), std::string::npos) << worker.realtimeSummary();
  // A command: handed over by setCommand() at once (nothing in flight), computed by the worker.
  ctl.setCommand(trajectory::PlannerCommand::goal(0.5, 0.0), m.time_s);
  Eigen::VectorXd q_ref(robot.model.nJoints());
  // The loop at a standstill in time (its clock does not move), so the merge point cannot pass
  // however long the worker takes; step() installs the plan once it is computed.
  for (int k = 0; k < 5000 && ctl.workerStats().plans_installed == 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ctl.step(m, q_ref);
  }
  EXPECT_EQ(ctl.workerStats().plans_installed, 1);
  EXPECT_GE(worker.jobs(), 1);
}

TEST(ControlWorker, WithRealTimeTheWorkerTakesTheSecondCpuOfTheProcess) {
  // The runners read the process's CPUs before pinning the loop's thread to the first one; the
  // worker must not land on the loop's CPU (at FIFO 70 under the loop's 80 it would starve there).
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  control::WalkingController ctl(robot, control::WalkingControllerOptions::fromConfig(cfg.root(), robot),
                                 qp::makeSolver("active-set"));
  const io::RobotMeasurement m = standingAtHome(robot);
  ctl.reset(m);
  const std::vector<int> cpus = currentAffinity();
  ASSERT_GE(cpus.size(), 2u) << "this machine has 2 cores";
  const auto worker = startControlWorker(true, {}, true, cpus, ctl);
  ASSERT_NE(worker, nullptr);
  EXPECT_NE(worker->realtimeSummary().find("CPU " + std::to_string(cpus[1])), std::string::npos)
      << worker->realtimeSummary();
  EXPECT_EQ(startControlWorker(false, {}, true, cpus, ctl), nullptr);
}

TEST(ControlWorker, RuntimeTableIsValidatedAtLoad) {
  std::ifstream in(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("\"../models/icub/robot.toml\""), std::string("\"../models/icub/robot.toml\"").size(),
               "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  const auto load = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    const auto file = io::ConfigFile::parse(t, "walk_worker.toml");
    return SimulatedRobotConfig::load(file.root(), "");
  };
  const SimulatedRobotConfig on = load("worker_thread = false", "worker_thread = true");
  EXPECT_TRUE(on.worker_thread);
  EXPECT_DOUBLE_EQ(on.worker.planning_lead_s, 0.02);
  for (const auto& [from, to, key] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"planning_lead_s = 0.02", "planning_lead_s = 2.0", "planning_lead_s"},
           {"planning_lead_s = 0.02", "planning_lead_s = -0.1", "planning_lead_s"},
           {"worker_thread = false", "worker_thread = 1", "worker_thread"},
           {"worker_thread = false", "worker_threads = true", "worker_threads"}}) {
    try {
      (void)load(from, to);
      ADD_FAILURE() << to << " was accepted";
    } catch (const io::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("walk_worker.toml:"), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace telewalk::runtime
