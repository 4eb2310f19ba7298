#pragma once
// The simulated robot as a server (`telewalk plant --serve ADDRESS`): the Simbody plant publishes a
// measurement every control period of wall time and applies the newest joint references it receives,
// over the robot protocol (io/robot_protocol.hpp). It is what a real robot's adapter does, so the
// controller's side is exercised as it would be on the robot: a deadline, late or missing messages.
#include <filesystem>
#include <string>

#include "io/robot_protocol.hpp"
#include "runtime/walk_run.hpp"

namespace telewalk::io {
class JsonWriter;
}

namespace telewalk::runtime {

struct PlantServerOptions {
  std::filesystem::path config = "config/walk.toml";  ///< its [robot] and [sim] (and the period)
  std::filesystem::path robot;                         ///< a robot TOML instead of the config's [robot]
  std::string engine;                                  ///< empty: the config's [sim] engine; else simbody, mujoco
  std::string address = "tcp://127.0.0.1:6000";        ///< measurements here, references on port + 1
  double duration_s = 120;          ///< at most this long (wall time from the first references)
  double wait_for_controller_s = 30;  ///< end if no controller answered within this long
  double reference_wait_s = 0.005;  ///< per cycle, wait this long for the answer to its measurement
  /// No references for this long: the controller is lost (servos hold). Checked once per cycle, so the
  /// loss is seen within loss_timeout_s + one period (0.09 s at 100 Hz).
  double loss_timeout_s = 0.08;
  double idle_exit_s = 1.0;         ///< end once a controller was lost this long (after it was seen)
  /// The robot's CURVE key pair file (`telewalk keygen`): both sockets encrypted. Empty: plain TCP.
  std::string key_file;
  /// Controllers' public keys allowed to connect (io::AuthorizedKeys; needs key_file).
  std::string authorized_keys;
  /// Bind a non-loopback address without key_file and authorized_keys (anyone who reaches the port
  /// could command the robot): refused unless this is set, and the summary then says so.
  bool insecure = false;
};

struct PlantServerSummary {
  std::string robot, address, profile;  ///< profile: the plant's [plant] profile (realistic, ideal)
  std::string engine;                   ///< simbody or mujoco
  /// How the link was secured (io::linkSecurityDescription): "curve, N authorized controller key(s)",
  /// "curve on loopback (any controller holding the public key)", "plain TCP on loopback" or "INSECURE: ...".
  std::string security;
  long cycles = 0;                 ///< measurements published while a controller was connected
  long answered = 0;               ///< cycles whose references arrived within reference_wait_s
  long missed = 0;                 ///< cycles integrated on the previous references (controller connected)
  long overruns = 0;               ///< cycles that started late (integration slower than the period)
  long controller_losses = 0;      ///< times the controller fell silent for loss_timeout_s
  bool controller_seen = false;
  bool fell = false;
  double fall_time_s = 0;
  std::string fall_reason;
  double simulated_s = 0, wall_s = 0;
  Percentiles latency_ms;          ///< measurement sent -> its references received (this clock)
  io::ProtocolStats link;
};

/// Runs until duration_s, a lost controller (idle_exit_s) or a fall; throws on bad config.
PlantServerSummary runPlantServer(const PlantServerOptions& options);
void writePlantServerJson(const PlantServerSummary& s, io::JsonWriter& w);

}  // namespace telewalk::runtime
