// Real-time factor of the Simbody plant (issue 14) and of the MuJoCo robot (issue 25): one simulated second of the iCub standing on both
// feet while its arms and torso follow a sinusoidal reference, per iteration, for the ideal and the
// realistic profile under several [sim] integrator settings. Counters: cpu_s_per_sim_s (process CPU
// time per simulated second, on one core: below 0.5 is the 2x target), wall_s_per_sim_s,
// evals_per_sim_s (force and acceleration evaluations, the cost driver), fallen.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <string>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/engine.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simbody_plant.hpp"

namespace {

using namespace telewalk;

struct Variant {
  const char* name;
  const char* plant;  // [plant] table
  const char* sim;    // [sim] table
};
// 0: the plant of before (error-controlled, no reflected inertia); the others as named.
const Variant kVariants[] = {
    {"ideal error-controlled", "profile = \"ideal\"\n", ""},
    {"realistic error-controlled, no reflected inertia", "profile = \"realistic\"\nreflected_inertia = false\n", ""},
    {"realistic error-controlled", "profile = \"realistic\"\n", ""},
    {"realistic error-controlled, friction transition 0.01", "profile = \"realistic\"\n",
     "friction_transition_mps = 0.01\n"},
    {"realistic fixed 2 ms semi-explicit-euler2", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler2\"\nfixed_step_s = 0.002\n"},
    {"realistic fixed 1 ms semi-explicit-euler", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler\"\nfixed_step_s = 0.001\n"},
    {"realistic fixed 2 ms semi-explicit-euler", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler\"\nfixed_step_s = 0.002\n"},
    {"realistic fixed 1 ms semi-explicit-euler, friction transition 0.01", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler\"\nfixed_step_s = 0.001\nfriction_transition_mps = 0.01\n"},
    {"realistic error-controlled, bristle friction", "profile = \"realistic\"\n", "friction_model = \"bristle\"\n"},
    {"realistic fixed 2 ms semi-explicit-euler2, bristle friction", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler2\"\nfixed_step_s = 0.002\nfriction_model = \"bristle\"\n"},
    {"realistic fixed 1 ms semi-explicit-euler, bristle friction", "profile = \"realistic\"\n",
     "integrator = \"semi-explicit-euler\"\nfixed_step_s = 0.001\nfriction_model = \"bristle\"\n"},
};

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One simulated second per iteration of `plant` (either engine) standing while its arms and torso follow
// a sinusoid; `evaluations` counts the engine's cost unit (Simbody: realizations; MuJoCo: physics steps).
template <class Evaluations>
void simulateSeconds(benchmark::State& state, const model::RobotDescription& robot, sim::SimulatedRobot& plant,
                     Evaluations evaluations) {
  model::RobotData d(robot.model);
  const Eigen::Isometry3d X_WB = model::basePoseFromFrame(robot.model, d, robot.home_posture, robot.frames.left_sole,
                                                          Eigen::Isometry3d::Identity());
  plant.reset(X_WB, robot.home_posture);
  io::RobotMeasurement m;
  m.joint_positions.resize(plant.nJoints());
  m.joint_velocities.resize(plant.nJoints());
  Eigen::VectorXd q = robot.home_posture;
  double wall = 0, cpu = 0, simulated = 0;
  const long evals0 = evaluations();
  for (auto _ : state) {
    const double t0_sim = plant.time();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = processCpuSeconds();
    try {
      for (int k = 0; k < 100; ++k) {
        plant.read(m);
        for (int j = 0; j < 11; ++j) q[j] = robot.home_posture[j] + 0.1 * std::sin(2 * plant.time() + j);
        plant.writePositionReferences(q);
        plant.waitForNextCycle();
      }
    } catch (const std::exception& e) {  // an unstable step size ends in a failed step
      state.SkipWithError((std::string("integration failed: ") + e.what()).substr(0, 160).c_str());
      return;
    }
    cpu += processCpuSeconds() - c0;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += plant.time() - t0_sim;
  }
  state.counters["cpu_s_per_sim_s"] = cpu / simulated;
  state.counters["wall_s_per_sim_s"] = wall / simulated;
  state.counters["evals_per_sim_s"] = static_cast<double>(evaluations() - evals0) / simulated;
  state.counters["fallen"] = plant.fallState().fallen ? 1 : 0;
}

void BM_PlantSimulatedSecond(benchmark::State& state) {
  const Variant& v = kVariants[state.range(0)];
  state.SetLabel(v.name);
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const io::ConfigFile f = io::ConfigFile::parse(std::string("[plant]\n") + v.plant + "[sim]\n" + v.sim, "bench.toml");
  const sim::SimbodyPlantOptions opt = sim::SimbodyPlantOptions::fromConfig(f.root().table("sim"));
  sim::SimbodyPlant plant(robot, opt, sim::PlantSetup::fromConfig(f.root()));
  simulateSeconds(state, robot, plant, [&plant] { return plant.integratorRealizations(); });
}
BENCHMARK(BM_PlantSimulatedSecond)
    ->ArgName("variant")
    ->DenseRange(0, static_cast<int>(sizeof(kVariants) / sizeof(kVariants[0])) - 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// Issue 25: the MuJoCo robot on the same robot and motion ([sim.mujoco] variants; evals = physics steps).
const Variant kMujocoVariants[] = {
    {"mujoco ideal 1 ms pyramidal", "profile = \"ideal\"\n", ""},
    {"mujoco realistic 1 ms pyramidal", "profile = \"realistic\"\n", ""},
    {"mujoco realistic 1 ms elliptic", "profile = \"realistic\"\n", "cone = \"elliptic\"\n"},
    {"mujoco realistic 0.5 ms pyramidal", "profile = \"realistic\"\n", "timestep_s = 0.0005\n"},
};

void BM_MujocoSimulatedSecond(benchmark::State& state) {
  const Variant& v = kMujocoVariants[state.range(0)];
  state.SetLabel(v.name);
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const io::ConfigFile f =
      io::ConfigFile::parse(std::string("[plant]\n") + v.plant + "[sim]\n[sim.mujoco]\n" + v.sim, "bench.toml");
  const sim::SimbodyPlantOptions opt = sim::SimbodyPlantOptions::fromConfig(f.root().table("sim"));
  const sim::EngineOptions engine = sim::EngineOptions::fromConfig(f.root().table("sim"), opt.period_s);
  sim::MujocoRobot plant(robot, opt, engine.mujoco, sim::PlantSetup::fromConfig(f.root()));
  simulateSeconds(state, robot, plant, [&plant] { return plant.steps(); });
}
BENCHMARK(BM_MujocoSimulatedSecond)
    ->ArgName("variant")
    ->DenseRange(0, static_cast<int>(sizeof(kMujocoVariants) / sizeof(kMujocoVariants[0])) - 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
