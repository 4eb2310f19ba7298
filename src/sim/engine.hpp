#pragma once
// Which physics engine simulates the robot: [sim] engine = "simbody" (the default, the project's own
// plant and the reference dynamics of the cross-checks) or "mujoco" (sim/mujoco/mujoco_robot.hpp), with
// MuJoCo's own parameters in [sim.mujoco]. One factory builds either, so runtime::ControlSession and the
// plant server take both unchanged; the walk and controller configs do not depend on the engine.
#include <memory>
#include <string>

#include "model/robot_description.hpp"
#include "sim/mujoco/mujoco_robot.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simbody_plant.hpp"
#include "sim/simulated_robot.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::sim {

enum class Engine { Simbody, Mujoco };
const char* toString(Engine engine);

/// The engine keys of [sim]: `engine` and the table [sim.mujoco].
struct EngineOptions {
  Engine engine = Engine::Simbody;
  MujocoOptions mujoco;

  /// The keys of [sim] read here (the table's other keys are the Simbody plant's and the timing's).
  static std::vector<std::string> configKeys() { return {"engine", "mujoco"}; }
  /// Reads [sim] engine and [sim.mujoco] (validated even when the engine is Simbody, so a config is
  /// checked whole); `period_s` is the control period the MuJoCo step must divide.
  static EngineOptions fromConfig(const io::ConfigTable& sim_table, double period_s);
  /// A command line's --engine ("simbody" | "mujoco"); empty keeps the config's. Throws io::ConfigError
  /// at key "--engine".
  void overrideEngine(const std::string& name);
};

/// The simulated robot of the chosen engine, built from the robot description and [sim] / [plant].
/// Keeps a reference to `robot.model` (Simbody): `robot` must outlive it.
std::unique_ptr<SimulatedRobot> makeSimulatedRobot(const model::RobotDescription& robot,
                                                   const SimbodyPlantOptions& sim, const EngineOptions& engine,
                                                   const PlantSetup& setup = {});

}  // namespace telewalk::sim
