// telewalk plant --serve ADDRESS [--config walk.toml] [--robot ROBOT.toml] [--duration S] [--json]
// The simulated robot as a server over the robot protocol (see src/io/robot_protocol.hpp).
#include <fmt/format.h>

#include "apps/cli_errors.hpp"
#include "apps/commands.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/robot_model.hpp"
#include "runtime/plant_server.hpp"

namespace telewalk::apps {

void addPlantCommands(CLI::App& app, int& exit_code) {
  CLI::App* plant = app.add_subcommand("plant", "The simulated robot as a server: measurements out, joint references in");
  static runtime::PlantServerOptions o;
  static std::string config = o.config.string(), robot;
  static bool json = false;
  plant->add_option("--serve", o.address, "Publish measurements here (tcp://host:P); references are taken on P+1")
      ->capture_default_str();
  plant->add_option("--config", config, "Config whose [robot] and [sim] tables set up the plant")->capture_default_str();
  plant->add_option("--robot", robot, "Robot description TOML instead of the config's [robot]");
  plant->add_option("--duration", o.duration_s, "Run at most this long [s] of wall time")->capture_default_str();
  plant->add_option("--wait", o.wait_for_controller_s, "End if no controller answered within this long [s]")
      ->capture_default_str();
  plant->add_option("--idle-exit", o.idle_exit_s, "End once the controller was lost this long [s]")->capture_default_str();
  plant->add_option("--reference-wait", o.reference_wait_s,
                    "Per cycle, wait this long for the references answering its measurement [s]")
      ->capture_default_str();
  plant->add_option("--engine", o.engine, "Physics engine over the config's [sim] engine: simbody or mujoco");
  plant->add_option("--key-file", o.key_file,
                    "The robot's CURVE key pair (`telewalk keygen`): encrypt both sockets of the robot protocol");
  plant->add_option("--authorized-keys", o.authorized_keys,
                    "Controller public keys (Z85, one per line, # comments) allowed to connect; every other "
                    "controller is refused and counted (needs --key-file)");
  plant->add_flag("--insecure", o.insecure,
                  "Serve a non-loopback address without --key-file and --authorized-keys (anyone who reaches the port "
                  "can command the robot)");
  plant->add_flag("--json", json, "Print the summary as one JSON object");
  plant->callback([&exit_code] {
    o.config = config;
    o.robot = robot;
    try {
      if (!(o.duration_s > 0) || !(o.reference_wait_s >= 0) || !(o.idle_exit_s > 0) || !(o.wait_for_controller_s > 0))
        throw std::invalid_argument("--duration, --wait and --idle-exit must be positive, --reference-wait >= 0");
      const runtime::PlantServerSummary s = runtime::runPlantServer(o);
      if (json) {
        io::JsonWriter w;
        runtime::writePlantServerJson(s, w);
        fmt::print("{}\n", w.str());
      } else {
        fmt::print("plant summary ({} at {}, {} profile, {} engine)\n", s.robot, s.address, s.profile, s.engine);
        fmt::print("  link security        {}{}\n", s.security,
                   s.link.refused_handshakes > 0
                       ? fmt::format("; {} handshake(s) refused from {} unknown controller key(s)", s.link.refused_handshakes,
                                     s.link.refused_keys)
                       : std::string());
        if (!s.controller_seen) {
          fmt::print("  no controller answered\n");
        } else {
          fmt::print("  cycles               {} published, {} answered in time, {} on the previous references, {} late starts\n",
                     s.cycles, s.answered, s.missed, s.overruns);
          fmt::print("  controller losses    {}\n", s.controller_losses);
          fmt::print("  fell                 {}\n", s.fell ? fmt::format("yes, at {:.2f} s ({})", s.fall_time_s, s.fall_reason) : "no");
          fmt::print("  time                 {:.2f} s simulated in {:.2f} s wall\n", s.simulated_s, s.wall_s);
          fmt::print("  latency              measurement -> references p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms\n",
                     s.latency_ms.p50, s.latency_ms.p99, s.latency_ms.max);
        }
        std::string reasons;  // every refused message under its reason
        for (std::size_t i = 1; i < s.link.refused.size(); ++i)
          if (s.link.refused[i] > 0)
            reasons += fmt::format("{}{} {}", reasons.empty() ? " (" : ", ", s.link.refused[i],
                                   io::toString(static_cast<io::ProtocolError>(i)));
        if (!reasons.empty()) reasons += ")";
        fmt::print("  link                 received {}, accepted {} ({} clamped into the joint limits), refused {}{}\n",
                   s.link.received, s.link.accepted, s.link.clamped, s.link.refusedTotal(), reasons);
      }
      exit_code = !s.controller_seen ? 3 : s.fell ? 1 : 0;
    } catch (const io::ConfigError& e) {
      reportError("plant", e);
      exit_code = 2;
    } catch (const model::ModelError& e) {
      reportError("plant", e);
      exit_code = 2;
    } catch (const std::invalid_argument& e) {
      reportError("plant", e);
      exit_code = 2;
    } catch (const std::exception& e) {
      reportError("plant", e);
      exit_code = 1;
    }
  });
}

}  // namespace telewalk::apps
