// telewalk walk --config config/walk.toml [--connect ADDRESS] [--robot ROBOT.toml] [--solver NAME] [--log run.mat] [--record-qp DIR] [--json]
#include <fmt/format.h>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/link_keys.hpp"
#include "apps/output_folder.hpp"
#include "apps/run_printing.hpp"
#include "runtime/walk_run.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "io/robot_link.hpp"
#include "model/robot_model.hpp"

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

void addWalkCommands(CLI::App& app, int& exit_code) {
  CLI::App* walk = app.add_subcommand("walk", "Scripted walk of the simulated iCub (stand, walk, turn, walk, stop)");
  static WalkRunOptions options;
  static bool json = false;
  static std::string config = "config/walk.toml", robot, log, solver, record_qp;
  static int view_port = -1;
  walk->add_option("--config", config, "Walk configuration TOML")->capture_default_str();
  walk->add_option("--robot", robot, "Robot description TOML to walk instead of the config's [robot] description");
  walk->add_option("--solver", solver, "QP backend for the whole-body QP (overrides [solver].name)");
  walk->add_option("--log", log, "Write every signal to this MATLAB v5 .mat file");
  walk->add_option("--view", view_port, "Serve the live 3D view on this port (0: any free port); paced at real time "
                                        "unless --pace says otherwise")->check(CLI::Range(0, 65535));
  static double pace = -1;
  walk->add_option("--pace", pace, "Simulated seconds per wall second (1: real time; 0: as fast as it runs); default "
                                   "1 with --view, else 0")->check(CLI::Range(0.0, 1000.0));
  walk->add_option("--record-qp", record_qp,
                   "Record every whole-body QP (Maros-Meszaros .mat files + index.csv) into this folder");
  walk->add_flag("--json", json, "Print the summary as one JSON object");
  static bool force = false;
  walk->add_flag("--force", force, "Record (--record-qp) into a folder that is not empty");
  walk->add_option("--timing", options.timing_override,
                   "Time-true simulation over the config's [sim] timing: ideal (the robot waits for the controller), "
                   "measured (this machine's cycle times delay the references) or profile (a recorded profile)");
  walk->add_option("--whole-body", options.whole_body_override,
                   "The whole-body layer over the config's [whole_body] mode: velocity (the paper's, position "
                   "references) or torque (accelerations, contact forces and joint torques)");
  walk->add_option("--engine", options.engine_override,
                   "Physics engine of the simulated robot over the config's [sim] engine: simbody or mujoco");
  static std::string timing_profile_out;
  walk->add_option("--write-timing-profile", timing_profile_out,
                   "Write the run's measured cycle times as a cycle-time profile ([sim] timing_profile) to this file");
  walk->add_flag("--realtime", options.realtime,
                 "Real-time settings on the control loop's thread: SCHED_FIFO 80, CPU 0, mlockall (each reported)");
  walk->add_option("--connect", options.connection.address,
                   "Walk the robot server at this address (`telewalk plant --serve`, robot protocol) instead of the "
                   "in-process plant");
  addConnectionKeyOptions(*walk, options.connection);
  walk->callback([&exit_code] {
    options.config = config;
    options.robot = robot;
    options.log = log;
    options.solver_override = solver;
    options.record_qp = record_qp;
    options.view_port = view_port;
    options.pace = pace >= 0 ? pace : (view_port >= 0 ? 1.0 : 0.0);
    options.write_timing_profile = timing_profile_out;
    if (const std::string why = checkRunOutputs(options.log, options.record_qp, timing_profile_out, force); !why.empty()) {
      reportError("walk", why);  // before the run: its outputs could not be written after it
      exit_code = 2;
      return;
    }
    try {
      checkConnectionKeys(options.connection);
      const WalkSummary s = runWalk(options);
      if (json) {
        io::JsonWriter w;
        writeSummaryJson(s, w);
        fmt::print("{}\n", w.str());
      } else {
        printSummary(s);
      }
      exit_code = s.fell || s.robot_lost ? 1 : 0;
    } catch (const io::ProtocolVersionError& e) {
      reportError("walk", e);
      exit_code = 2;
    } catch (const std::invalid_argument& e) {
      reportError("walk", e);
      exit_code = 2;
    } catch (const io::ConfigError& e) {
      reportError("walk", e);
      exit_code = 2;
    } catch (const model::ModelError& e) {
      reportError("walk", e);
      exit_code = 2;
    } catch (const std::runtime_error& e) {  // a robot that does not answer
      reportError("walk", e);
      exit_code = 1;
    }
  });
}

}  // namespace telewalk::apps
