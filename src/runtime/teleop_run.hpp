#pragma once
// The two sides of teleoperation as runnable loops: the operator (a source -> VR retargeting -> link)
// and the robot (link -> treadmill application -> walking controller -> simulated iCub).
#include <filesystem>
#include <string>

#include "runtime/walk_run.hpp"
#include "io/operator_link.hpp"

namespace telewalk::runtime {

struct OperatorRunOptions {
  std::filesystem::path config = "config/teleop.toml";
  std::string source = "scripted";  ///< "scripted" or a recorded session CSV path
  std::string address = "tcp://127.0.0.1:5555";
  std::string server_key;           ///< robot's CURVE public key (Z85) when the link is encrypted
  /// The operator's own CURVE key pair (`keygen --out`), whose public key is in the robot's
  /// --authorized-keys; empty: a fresh pair per run (heard only by a robot without authorized keys).
  std::string key_file;
  double duration_s = -1;           ///< < 0: the whole source
  bool emergency_stop_at_end = false;
};

struct OperatorRunSummary {
  long published = 0;
  double duration_s = 0;
  // What the robot said back (io/robot_state_link.hpp); robot_states == 0: it never answered (wrong
  // address or CURVE key, or no robot).
  long robot_states = 0, robot_states_refused = 0;
  long robot_received = 0, robot_accepted = 0, robot_dropped = 0;  ///< the robot's own link counters
  std::string robot_safety = "unknown";
  Percentiles round_trip_ms;  ///< command sent -> the robot's state confirming it, operator's clock
};

OperatorRunSummary runOperator(const OperatorRunOptions& options);

struct RobotRunOptions {
  std::filesystem::path config = "config/teleop.toml";
  std::string address = "tcp://127.0.0.1:5555";
  std::string key_file;             ///< CURVE server key pair file; empty: no encryption
  /// Operator public keys allowed to connect (io::AuthorizedKeys, needs key_file); empty: any operator
  /// holding the robot's public key is heard.
  std::string authorized_keys;
  /// Bind a non-loopback address without authorized keys anyway (refused otherwise; the summary then
  /// says INSECURE).
  bool insecure = false;
  double state_rate_hz = 30;        ///< robot -> operator state messages (on the command port + 1)
  double duration_s = 60;           ///< at most this long
  double idle_exit_s = 3.0;         ///< end once the operator was seen and then silent this long, standing
  std::string solver_override;
  std::filesystem::path log;
  std::filesystem::path record_qp;  ///< every whole-body QP of the run to this folder (see walk)
  int view_port = -1;               ///< >= 0: live 3D view on this port
  RobotConnection connection;       ///< empty address: the in-process Simbody plant
  bool realtime = false;            ///< real-time settings on the loop's thread (runtime/realtime.hpp)
  /// Whose clock the operator lives on. "wall": another process (`telewalk operator`, a person) over
  /// the link in real time; the loop is paced at the period. "sim": the scripted operator of the
  /// config's [operator] table runs in this process on simulated time, its messages handed to the same
  /// receiver checks (RobotCommandReceiver::accept) with the simulated clock as the link's clock (the
  /// socket stays bound but is not read: no outside operator is heard), and
  /// the loop runs as fast as it can: the whole script is covered however slow the machine (campaign
  /// jobs, `demo --operator-clock sim`).
  std::string operator_clock = "wall";
  std::string timing_override;      ///< empty: the config's [sim] timing; else "ideal", "measured", "profile"
  std::string whole_body_override;  ///< empty: the config's [whole_body] mode; else "velocity", "torque"
  std::string engine_override;      ///< empty: the config's [sim] engine; else "simbody", "mujoco"
};

struct RobotRunSummary {
  WalkSummary walk;
  long states_published = 0;        ///< robot -> operator state messages
  io::LinkStats link;
  /// The operator link's protection: "curve, N authorized operator key(s)", "curve on loopback (any
  /// operator holding the public key)", "plain TCP on loopback", or "INSECURE: ..." (--insecure).
  std::string link_security;
  Percentiles latency_ms;           ///< operator sample -> joint reference
  long link_timeouts = 0;           ///< times the robot stopped because commands stopped
  bool emergency_stopped = false;
  std::string emergency_stop_source;  ///< "link" (the operator's message) or "view" (the page's button)
  long rejected_yaw_jumps = 0;
  /// What the operator page measured (live view only; reports == 0: no page reported): operator
  /// head command sent -> eye frame drawn showing the state that used it, and the eye view's rate.
  double page_latency_p50_ms = 0, page_latency_p99_ms = 0, page_eye_fps = 0;
  long page_latency_samples = 0, page_reports = 0;
  // How well the robot follows the operator (cycles with a fresh command): the operator's heading on
  // the treadmill against the robot's true base heading, both from where they were aligned; and the
  // operator's speed (saturated to what the robot may walk) against the robot's over the last second.
  double heading_error_rms_deg = 0, heading_error_final_deg = 0, heading_error_max_deg = 0;
  double speed_error_rms_mps = 0;
  long following_samples = 0;
};

RobotRunSummary runRobot(const RobotRunOptions& options);
void writeRobotSummaryJson(const RobotRunSummary& s, io::JsonWriter& w);

}  // namespace telewalk::runtime
