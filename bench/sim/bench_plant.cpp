// Real-time factor of the Simbody plant (issue 14): one simulated second of the iCub standing on both
// feet while its arms and torso follow a sinusoidal reference, per iteration, for the ideal and the
// realistic profile, with the default friction transition velocity (0.05 m/s) and a finer one
// (0.01 m/s, less creep of loaded feet). Counter wall_s_per_sim_s: below 0.5 is the 2x target.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simbody_plant.hpp"

namespace {

using namespace telewalk;

void BM_PlantSimulatedSecond(benchmark::State& state) {
  const bool realistic = state.range(0) != 0;
  const double transition = state.range(1) / 1000.0;
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  model::RobotData d(robot.model);
  const Eigen::Isometry3d X_WB = model::basePoseFromFrame(robot.model, d, robot.home_posture, robot.frames.left_sole,
                                                          Eigen::Isometry3d::Identity());
  const io::ConfigFile f = io::ConfigFile::parse(
      std::string("[plant]\nprofile = \"") + (realistic ? "realistic" : "ideal") + "\"\n", "bench.toml");
  sim::SimbodyPlantOptions opt;
  opt.friction_transition_mps = transition;
  sim::SimbodyPlant plant(robot, opt, sim::PlantSetup::fromConfig(f.root()));
  plant.reset(X_WB, robot.home_posture);
  io::RobotMeasurement m;
  m.joint_positions.resize(plant.nJoints());
  m.joint_velocities.resize(plant.nJoints());
  Eigen::VectorXd q = robot.home_posture;
  double wall = 0, simulated = 0;
  for (auto _ : state) {
    const double t0_sim = plant.time();
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 100; ++k) {
      plant.read(m);
      for (int j = 0; j < 11; ++j) q[j] = robot.home_posture[j] + 0.1 * std::sin(2 * plant.time() + j);
      plant.writePositionReferences(q);
      plant.waitForNextCycle();
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += plant.time() - t0_sim;
  }
  state.counters["wall_s_per_sim_s"] = wall / simulated;
  state.counters["fallen"] = plant.fallState().fallen ? 1 : 0;
}
BENCHMARK(BM_PlantSimulatedSecond)
    ->ArgNames({"realistic", "transition_mmps"})
    ->Args({0, 50})
    ->Args({1, 50})
    ->Args({1, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
