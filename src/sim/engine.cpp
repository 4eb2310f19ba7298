#include "sim/engine.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/config.hpp"

namespace telewalk::sim {

const char* toString(Engine engine) { return engine == Engine::Mujoco ? "mujoco" : "simbody"; }

EngineOptions EngineOptions::fromConfig(const io::ConfigTable& t, double period_s) {
  EngineOptions o;
  o.engine = t.getChoice("engine", "simbody", {"simbody", "mujoco"}) == "mujoco" ? Engine::Mujoco : Engine::Simbody;
  if (auto mj = t.optionalTable("mujoco")) {
    o.mujoco = MujocoOptions::fromConfig(*mj, period_s);
  } else if (o.engine == Engine::Mujoco) {
    // The default step must divide the period too (MujocoOptions::fromConfig checks a given one).
    const double steps = period_s / o.mujoco.timestep_s;
    if (std::abs(steps - std::round(steps)) > 1e-6)
      t.fail("engine", fmt::format("MuJoCo's default step {} s does not divide the control period {} s: set [sim.mujoco] "
                                   "timestep_s", o.mujoco.timestep_s, period_s));
  }
  return o;
}

void EngineOptions::overrideEngine(const std::string& name) {
  if (name.empty()) return;
  if (name == "simbody") engine = Engine::Simbody;
  else if (name == "mujoco") engine = Engine::Mujoco;
  else throw io::ConfigError("", 0, 0, "--engine", fmt::format("expected simbody or mujoco, got '{}'", name));
}

std::unique_ptr<SimulatedRobot> makeSimulatedRobot(const model::RobotDescription& robot, const SimbodyPlantOptions& sim,
                                                   const EngineOptions& engine, const PlantSetup& setup) {
  if (engine.engine == Engine::Mujoco) return std::make_unique<MujocoRobot>(robot, sim, engine.mujoco, setup);
  return std::make_unique<SimbodyPlant>(robot, sim, setup);
}

}  // namespace telewalk::sim
