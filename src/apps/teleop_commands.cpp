// telewalk operator / robot / demo: the two teleoperation processes over ZeroMQ, and both in one go.
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "apps/link_keys.hpp"
#include "apps/output_folder.hpp"
#include "apps/run_printing.hpp"
#include "runtime/deploy_bundle.hpp"
#include "runtime/teleop_run.hpp"
#include "io/robot_link.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/robot_model.hpp"

namespace telewalk::apps {

using namespace runtime;  // the runner and its summaries

namespace {

template <typename F>
int guarded(const char* what, F&& f) {
  try {
    return f();
  } catch (const io::ConfigError& e) {
    reportError(what, e);
    return 2;
  } catch (const model::ModelError& e) {
    reportError(what, e);
    return 2;
  } catch (const io::ProtocolVersionError& e) {
    reportError(what, e);
    return 2;
  } catch (const std::invalid_argument& e) {
    reportError(what, e);
    return 2;
  } catch (const std::exception& e) {
    reportError(what, e);
    return 1;
  }
}

// `operator_json`: the operator process's own --json summary (demo), added as "operator"; empty: none.
int printRobot(const RobotRunSummary& s, bool json, const std::string& operator_json = {}) {
  if (json) {
    io::JsonWriter w;
    writeRobotSummaryJson(s, w);
    std::string out = w.str();
    if (!operator_json.empty() && out.size() > 2 && out.back() == '}') {  // one more field of the object
      out.pop_back();
      out += ",\"operator\":" + operator_json + "}";
    }
    fmt::print("{}\n", out);
  } else {
    printRobotSummary(s);
  }
  return s.walk.fell || s.walk.robot_lost ? 1 : 0;
}

}  // namespace

void addTeleopCommands(CLI::App& app, int& exit_code) {
  static OperatorRunOptions op;
  static RobotRunOptions rb;
  static bool json = false, sim = true;
  static std::string config = "config/teleop.toml";

  CLI::App* opc = app.add_subcommand("operator", "Operator side: a source (scripted or a session CSV) -> VR retargeting -> link");
  opc->add_option("--config", config, "Teleoperation configuration TOML")->capture_default_str();
  opc->add_option("--source", op.source, "\"scripted\", a recorded session CSV, or a bridge's ZeroMQ endpoint (tcp://...) publishing session rows")->capture_default_str();
  opc->add_option("--address", op.address, "Robot's ZeroMQ endpoint")->capture_default_str();
  opc->add_option("--server-key", op.server_key, "Robot's CURVE public key (Z85) to encrypt the link");
  opc->add_option("--key-file", op.key_file,
                  "This operator's CURVE key pair (`telewalk keygen --client`), whose public key is in the robot's "
                  "--authorized-keys (needs --server-key)");
  opc->add_option("--duration", op.duration_s, "Stop after this many seconds of the source");
  opc->add_flag("--estop-at-end", op.emergency_stop_at_end, "Send an emergency stop when the source ends");
  opc->add_flag("--json", json, "Print the summary as one JSON object");
  opc->callback([&exit_code] {
    exit_code = guarded("operator", [] {
      if (!op.server_key.empty())
        if (const std::string why = io::CurveKeys::keyProblem(op.server_key); !why.empty())
          throw std::invalid_argument("--server-key: " + why);
      if (!op.key_file.empty()) {
        if (op.server_key.empty()) throw std::invalid_argument("--key-file needs --server-key (the robot's public key)");
        try {
          (void)io::CurveKeys::load(op.key_file);
        } catch (const std::runtime_error& e) {
          throw std::invalid_argument(std::string("--key-file: ") + e.what());
        }
      }
      op.config = config;
      const OperatorRunSummary s = runOperator(op);
      if (json) {
        io::JsonWriter w;
        w.beginObject();
        w.field("telewalk_version", telewalkVersion());
        w.field("published", s.published);
        w.field("duration_s", s.duration_s);
        w.key("robot");
        w.beginObject();
        w.field("states", s.robot_states);
        w.field("states_refused", s.robot_states_refused);
        w.field("received", s.robot_received);
        w.field("accepted", s.robot_accepted);
        w.field("dropped", s.robot_dropped);
        w.field("safety", s.robot_safety);
        writePercentilesJson(w, "round_trip_ms", s.round_trip_ms);
        w.endObject();
        w.endObject();
        fmt::print("{}\n", w.str());
      } else if (s.robot_states == 0) {
        fmt::print(stderr, "operator: published {} commands in {:.1f} s; the robot never answered (wrong address or "
                           "CURVE key, or no robot): nothing is known to have arrived\n", s.published, s.duration_s);
      } else {
        fmt::print(stderr, "operator: published {} commands in {:.1f} s; the robot accepted {} and dropped {} (its "
                           "counters), safety {}; round trip p50 {:.2f} ms, p99 {:.2f} ms\n", s.published,
                   s.duration_s, s.robot_accepted, s.robot_dropped, s.robot_safety, s.round_trip_ms.p50,
                   s.round_trip_ms.p99);
      }
      return s.robot_states == 0 ? 1 : 0;
    });
  });

  CLI::App* kg = app.add_subcommand(
      "keygen", "Write a CURVE key pair: a server's (robot: --key-file) or, with --client, an operator's or controller's");
  static std::string key_out;
  static bool key_force = false, key_client = false;
  kg->add_option("--out", key_out,
                 "Key pair file to write (public line, secret line; mode 0600); the public key alone goes to FILE.pub, "
                 "an authorized-keys file for the other end")
      ->required();
  kg->add_flag("--force", key_force, "Overwrite existing files");
  kg->add_flag("--client", key_client,
               "A client's pair (operator --key-file, walk/robot --connect-key-file): FILE.pub goes into the server's "
               "--authorized-keys");
  kg->add_flag("--json", json, "Print the public key as one JSON object");
  kg->callback([&exit_code] {
    exit_code = guarded("keygen", [] {
      const std::string pub_out = key_out + ".pub";
      std::error_code ec;
      for (const std::string& path : {key_out, pub_out}) {
        if (std::filesystem::exists(path, ec) && !key_force)
          throw std::invalid_argument(path + ": exists (a key pair is not overwritten without --force)");
        if (const std::string why = checkOutputFile(path); !why.empty()) throw std::invalid_argument("--out: " + why);
      }
      const io::CurveKeys keys = io::CurveKeys::generate();
      keys.save(key_out);
      std::filesystem::permissions(key_out, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write,
                                   std::filesystem::perm_options::replace, ec);
      keys.savePublic(pub_out, fmt::format("telewalk {} public key of {}", key_client ? "client" : "server", key_out));
      if (json) {
        io::JsonWriter w;
        w.beginObject();
        w.field("telewalk_version", telewalkVersion());
        w.field("key_file", key_out);
        w.field("public_key_file", pub_out);
        w.field("role", key_client ? "client" : "server");
        w.field("public_key", keys.public_key);
        w.endObject();
        fmt::print("{}\n", w.str());
      } else if (key_client) {
        fmt::print("wrote {} (mode 0600) and {}\npublic key (add it to the server's --authorized-keys file, e.g. cat {} "
                   ">> authorized_keys): {}\n", key_out, pub_out, pub_out, keys.public_key);
      } else {
        fmt::print("wrote {} (mode 0600) and {}\npublic key (give it to the clients: operator --server-key, "
                   "--connect-server-key): {}\n", key_out, pub_out, keys.public_key);
      }
      if (std::fflush(stdout) != 0 || std::ferror(stdout))
        throw std::runtime_error("cannot write the public key to standard output (it is in " + key_out + ")");
      return 0;
    });
  });

  CLI::App* rbc = app.add_subcommand("robot", "Robot side: link -> treadmill app -> walking controller -> robot");
  rbc->add_option("--config", config, "Teleoperation configuration TOML")->capture_default_str();
  rbc->add_flag("--sim,!--no-sim", sim, "Run on the Simbody iCub (the only robot interface in this build)");
  rbc->add_option("--address", rb.address, "ZeroMQ endpoint to bind")->capture_default_str();
  rbc->add_flag("--realtime", rb.realtime,
                "Real-time settings on the control loop's thread: SCHED_FIFO 80, CPU 0, mlockall (each reported)");
  rbc->add_option("--connect", rb.connection.address,
                  "Run against the robot server at this address (`telewalk plant --serve`, robot protocol) instead of "
                  "the in-process plant");
  rbc->add_option("--key-file", rb.key_file, "CURVE server key pair (public, secret lines): encrypt the operator link");
  rbc->add_option("--authorized-keys", rb.authorized_keys,
                  "Operator public keys (Z85, one per line, # comments) allowed to connect; every other operator is "
                  "refused and counted (needs --key-file)");
  rbc->add_flag("--insecure", rb.insecure,
                "Bind a non-loopback --address without --key-file and --authorized-keys anyway (refused otherwise: "
                "anyone reaching the port could drive the robot)");
  addConnectionKeyOptions(*rbc, rb.connection);
  rbc->add_option("--duration", rb.duration_s, "Run at most this long [s]")->capture_default_str();
  rbc->add_option("--idle-exit", rb.idle_exit_s, "End once the operator went silent this long [s]")->capture_default_str();
  rbc->add_option("--solver", rb.solver_override, "QP backend");
  rbc->add_option("--timing", rb.timing_override,
                  "Time-true simulation over the config's [sim] timing: ideal, measured or profile");
  rbc->add_option("--engine", rb.engine_override, "Physics engine of the in-process robot: simbody or mujoco");
  rbc->add_option("--log", rb.log, "Write every signal to this MATLAB v5 .mat file");
  rbc->add_option("--record-qp", rb.record_qp, "Record every whole-body QP to this folder (.mat + index.csv)");
  rbc->add_option("--view", rb.view_port, "Serve the live 3D view on this port (0: any free port)")->check(CLI::Range(0, 65535));
  rbc->add_flag("--json", json, "Print the summary as one JSON object");
  static bool force = false;
  rbc->add_flag("--force", force, "Record (--record-qp) into a folder that is not empty");
  rbc->callback([&exit_code] {
    exit_code = guarded("robot", [] {
      if (!sim && !rb.connection.remote())
        throw std::runtime_error("--no-sim needs --connect ADDRESS (a robot that speaks the robot protocol)");
      rb.config = config;
      if (const std::string why = checkRunOutputs(rb.log, rb.record_qp, {}, force); !why.empty())
        throw std::invalid_argument(why);
      if (!rb.key_file.empty()) {  // a bad key file is bad input (exit 2), found before the robot starts
        try {
          (void)io::CurveKeys::load(rb.key_file);
        } catch (const std::runtime_error& e) {
          throw std::invalid_argument(std::string("--key-file: ") + e.what());
        }
      }
      if (!rb.authorized_keys.empty()) {
        if (rb.key_file.empty()) throw std::invalid_argument("--authorized-keys needs --key-file (the robot's CURVE key pair)");
        (void)io::AuthorizedKeys::load(rb.authorized_keys);  // file:line of a bad key, exit 2, before the robot starts
      }
      checkConnectionKeys(rb.connection);
      return printRobot(runRobot(rb), json);
    });
  });

  CLI::App* demo = app.add_subcommand("demo", "The scripted operator driving the simulated iCub: two processes over loopback");
  demo->add_option("--config", config, "Teleoperation configuration TOML")->capture_default_str();
  demo->add_option("--address", rb.address, "Loopback endpoint")->capture_default_str();
  demo->add_option("--solver", rb.solver_override, "QP backend");
  demo->add_option("--whole-body", rb.whole_body_override,
                   "The whole-body layer over the config's [whole_body] mode: velocity or torque");
  demo->add_option("--timing", rb.timing_override,
                   "Time-true simulation over the config's [sim] timing: ideal, measured or profile (in-process robot)");
  demo->add_option("--engine", rb.engine_override, "Physics engine of the in-process robot: simbody or mujoco");
  static std::string demo_log = "demo.mat";
  demo->add_option("--log", demo_log, "Where the run's .mat log is written")->capture_default_str();
  demo->add_option("--record-qp", rb.record_qp, "Record every whole-body QP to this folder (.mat + index.csv)");
  demo->add_option("--view", rb.view_port, "Serve the live 3D view on this port (0: any free port)")->check(CLI::Range(0, 65535));
  demo->add_flag("--json", json, "Print the summary as one JSON object");
  demo->add_flag("--force", force, "Record (--record-qp) into a folder that is not empty");
  static bool three_processes = false;
  static std::string plant_address = "tcp://127.0.0.1:6010";
  demo->add_flag("--plant-process", three_processes,
                 "Three processes: operator, controller and the simulated robot (`plant --serve`), over the robot protocol");
  demo->add_option("--plant-address", plant_address, "The robot server's address with --plant-process")->capture_default_str();
  demo->add_option("--operator-clock", rb.operator_clock,
                   "\"wall\": the operator is its own process, in real time; \"sim\": the scripted operator runs in "
                   "the robot's process on simulated time, so the whole script is covered however slow the machine "
                   "(the campaign's teleop jobs)")
      ->check(CLI::IsMember({"wall", "sim"}))
      ->capture_default_str();
  demo->callback([&exit_code] {
    exit_code = guarded("demo", [] {
      rb.config = config;
      rb.log = demo_log;
      if (const std::string why = checkRunOutputs(rb.log, rb.record_qp, {}, force); !why.empty())
        throw std::invalid_argument(why);
      // The operator is its own process, as on the operator's machine: this executable, re-run (with
      // the operator on simulated time it runs inside runRobot instead).
      const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
      std::fflush(stdout);
      // With --json the operator's summary (published, accepted, round trip) joins the robot's: the
      // operator writes it as JSON to a file of this process, read once both have ended.
      const std::filesystem::path operator_json =
          std::filesystem::temp_directory_path() / fmt::format("telewalk_demo_operator_{}.json", getpid());
      struct RemoveOnExit {  // whatever the run's outcome
        std::filesystem::path file;
        ~RemoveOnExit() {
          std::error_code ec;
          std::filesystem::remove(file, ec);
        }
      } cleanup{operator_json};
      const pid_t pid = rb.operator_clock == "sim" ? 0 : fork();
      if (pid < 0) throw std::runtime_error("fork failed");
      if (pid == 0 && rb.operator_clock != "sim") {
        usleep(300000);  // let the robot bind first (PUB/SUB drops what is sent before connecting)
        if (json) {
          if (std::freopen(operator_json.c_str(), "w", stdout) == nullptr) _exit(127);
          execl(self.c_str(), self.c_str(), "operator", "--config", config.c_str(), "--address", rb.address.c_str(),
                "--json", static_cast<char*>(nullptr));
        } else {
          execl(self.c_str(), self.c_str(), "operator", "--config", config.c_str(), "--address", rb.address.c_str(),
                static_cast<char*>(nullptr));
        }
        _exit(127);
      }
      pid_t plant_pid = -1;
      if (three_processes) {
        plant_pid = fork();
        if (plant_pid < 0) throw std::runtime_error("fork failed");
        if (plant_pid == 0) {
          if (json) freopen("/dev/null", "w", stdout);
          execl(self.c_str(), self.c_str(), "plant", "--serve", plant_address.c_str(), "--config", config.c_str(),
                static_cast<char*>(nullptr));
          _exit(127);
        }
        rb.connection.address = plant_address;
      }
      const RobotRunSummary s = runRobot(rb);
      int status = 0;
      if (pid > 0) waitpid(pid, &status, 0);
      if (plant_pid > 0) waitpid(plant_pid, &status, 0);  // it ends on its own once the controller is gone
      std::string operator_summary;
      if (json && pid > 0) {
        std::ifstream in(operator_json);
        std::stringstream text;
        text << in.rdbuf();
        operator_summary = text.str();
        while (!operator_summary.empty() && std::isspace(static_cast<unsigned char>(operator_summary.back())))
          operator_summary.pop_back();
        if (operator_summary.empty()) operator_summary = "null";  // the operator ended without a summary
      }
      const int code = printRobot(s, json, operator_summary);
      // The paper's plots from the log, by `telewalk plot` (matplotlib), into <log stem>_plots/.
      const std::string plots = std::filesystem::path(rb.log).replace_extension("").string() + "_plots";
      std::fflush(stdout);  // the summary first, then what the plot process prints
      const pid_t plot_pid = fork();
      if (plot_pid == 0) {
        if (json) freopen("/dev/null", "w", stdout);
        // --force: the folder is this log's figures, rewritten with it at each run.
        execl(self.c_str(), self.c_str(), "plot", rb.log.c_str(), "--out", plots.c_str(), "--force",
              static_cast<char*>(nullptr));
        _exit(127);
      }
      int plot_status = 0;
      if (plot_pid > 0) waitpid(plot_pid, &plot_status, 0);
      const bool plotted = plot_pid > 0 && WIFEXITED(plot_status) && WEXITSTATUS(plot_status) == 0;
      if (!json) fmt::print("log written to {}; plots {}\n", rb.log.string(), plotted ? "written to " + plots + "/" : "failed");
      return code;
    });
  });
}

}  // namespace telewalk::apps
