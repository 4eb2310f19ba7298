#pragma once
// The scripted walk: the simulated iCub stands, then follows a goal sequence (walks and in-place turns)
// while the hands follow a scripted reaching motion. Shared by `telewalk walk` and its tests.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/worker_stats.hpp"
#include "control/zmp_stats.hpp"
#include "runtime/deploy_bundle.hpp"
#include "runtime/robot_connection.hpp"

namespace telewalk::io {
class JsonWriter;
class ConfigTable;
}

namespace telewalk::runtime {

struct ScenarioStep {
  enum class Kind { Walk, Turn, Stop } kind = Kind::Stop;
  double amount = 0;  ///< m for Walk, rad for Turn (positive: left)
};

struct WalkRunOptions {
  std::filesystem::path config;
  std::filesystem::path robot;  ///< empty: the config's [robot] description; else this robot TOML
  std::string solver_override;  ///< empty: the config's [solver] name
  std::filesystem::path log;    ///< empty: no log
  std::filesystem::path record_qp;  ///< empty: no recording; else every whole-body QP to this folder
  int view_port = -1;               ///< >= 0: serve the live 3D view on this port (0: any free port)
  /// > 0: simulated seconds per wall second (1: real time): the loop waits between cycles so that a
  /// person watching the view sees the walk at this speed; 0: as fast as the machine runs.
  double pace = 0;
  RobotConnection connection;       ///< empty address: the in-process Simbody plant
  bool realtime = false;            ///< real-time settings on the loop's thread (runtime/realtime.hpp)
  std::string timing_override;      ///< empty: the config's [sim] timing; else "ideal", "measured", "profile"
  std::string whole_body_override;  ///< empty: the config's [whole_body] mode; else "velocity", "torque"
  std::string engine_override;      ///< empty: the config's [sim] engine; else "simbody", "mujoco"
  std::filesystem::path write_timing_profile;  ///< non-empty: the run's measured cycle times to this file
};

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};

/// Time-true simulation ([sim] timing, sim/cycle_timing.hpp): what the controller's computation time did
/// to the robot. In ideal mode only `mode` is set.
struct CycleTimingSummary {
  std::string mode = "ideal";          ///< "ideal", "measured" or "profile"
  std::string deadline_policy = "hold";
  double cpu_scale = 1.0;
  long cycles = 0;                     ///< cycles timed
  long deadline_misses = 0;            ///< computations longer than the period
  long missed_boundaries = 0;          ///< period boundaries passed on held references
  long dropped_references = 0;         ///< late references discarded (skip-next)
  bool paced_to_wall_clock = false;    ///< simulated time held to the wall clock (a worker thread)
  long behind_wall_clock = 0;          ///< paced: cycles that started more than a period late in wall time
  Percentiles computation_ms;          ///< the computation time as simulated (scaled)
  Percentiles delay_ms;                ///< measurement time (sensor latency included) -> references applied
};

struct WalkSummary {
  std::string solver;
  double pace = 0;                    ///< WalkRunOptions::pace (0: unpaced)
  std::string whole_body_mode = "velocity";  ///< the whole-body layer: "velocity" or "torque"
  std::string robot;                  ///< the robot description's name
  std::string plant_profile;          ///< the simulated robot's [plant] profile ("realistic", "ideal")
  std::string engine;                 ///< the in-process robot's engine ("simbody", "mujoco"); empty: remote
  std::string base_estimator;         ///< the controller's base estimator source
  double plant_mass_kg = 0, model_mass_kg = 0;  ///< the simulated robot's mass and the controller's
  double com_height_m = 0;            ///< CoM height the controller used
  std::vector<std::string> warnings;  ///< robot and config warnings (overrides, capped limits, tasks off)
  std::optional<DeployInfo> deploy;   ///< the run's config is a deploy bundle: what checked it, where, when
  bool fell = false;
  double fall_time_s = 0;
  std::string fall_reason;
  double simulated_s = 0;
  double distance_walked_m = 0;
  bool has_goal = true;  ///< false for teleoperation: no scripted goal, no final pose error
  double final_position_error_m = 0, final_yaw_error_deg = 0;
  double plan_final_error_m = 0;  ///< the true mid-feet point from the plan's at the end [m]
  /// Ground truth at the end: the true base position [m] in W, and the mid-feet point [m] and yaw [rad].
  Eigen::Vector3d final_true_base_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d final_mid_feet_W = Eigen::Vector3d::Zero();  ///< x, y, yaw
  int steps = 0;
  double com_rms_m = 0, feet_rms_m = 0;
  double hand_position_rms_m[2] = {0, 0}, hand_orientation_rms_deg[2] = {0, 0};
  Percentiles qp_time_us, cycle_time_us;
  CycleTimingSummary timing;         ///< [sim] timing
  long qp_solves = 0, qp_failures = 0;
  int qp_median_active_inequalities = 0;  ///< over the solves
  /// Torque layer: the largest max_j |tau_j| / tau_max_j and friction ratio |f_t| / (mu f_n) the QP
  /// commanded over the run (0 in velocity mode).
  double torque_limit_ratio_max = 0, friction_ratio_max = 0;
  long qp_with_active_inequalities = 0;  ///< solves that ended with an inequality (a joint limit) in the working set
  int qp_max_active_inequalities = 0;    ///< the most at once
  double period_s = 0;
  double real_time_factor = 0;  ///< wall seconds of integration per simulated second
  bool scenario_completed = false;
  bool emergency_stopped = false;  ///< the view's e-stop (walk --view); the run is then not completed
  int cycles = 0;
  long qp_recorded = 0, qp_record_dropped = 0;  ///< with WalkRunOptions::record_qp
  Percentiles record_copy_us;                   ///< time of the in-loop copy into the recorder
  // The robot across the protocol (walk/robot --connect); in-process: robot_interface only.
  std::string robot_interface;       ///< what the controller ran against
  bool remote = false;
  bool robot_lost = false;           ///< the run ended because the robot fell silent (RobotConnection::give_up_s)
  long robot_losses = 0;             ///< times no measurement came within loss_timeout_s
  long robot_missed_cycles = 0;      ///< robot cycles this controller did not answer
  /// Cycles the robot integrated on the previous references because this controller's came late or
  /// not at all, as the robot counts them (robot protocol v2); -1: the robot does not report it.
  long robot_late_cycles = -1;
  long protocol_refused = 0;         ///< robot messages refused (size, CRC, joint count, non-finite, ...)
  Percentiles robot_latency_ms;      ///< measurement arrival -> references sent, controller's clock
  std::string realtime_settings;     ///< empty: not requested; else what was applied or refused
  bool worker_thread = false;        ///< [runtime] worker_thread: replanning and the MPC on a second thread
  control::WorkerStats worker;       ///< its counters
  std::string worker_settings;       ///< the worker thread's settings ("off": none requested)
  /// Base estimate against the simulator's ground truth: position error at the end, largest, and of
  /// the change since the start (the start is common, so this is the estimate's drift).
  double estimate_drift_final_m = 0, estimate_drift_max_m = 0;
  /// Ground-truth slip of the loaded feet (in-process plant only, sim::SimulatedRobot::footSlip): both
  /// feet's path length [m] and the norm of their summed net displacement [m], the part of the drift
  /// that leg odometry cannot see.
  double foot_slip_path_m = 0, foot_slip_net_m = 0;
  long sensor_contact_switches = 0;  ///< touchdowns and lift-offs the contact detector saw (foot forces)
  long plan_contact_switches = 0;    ///< the same counted on the plan's contact flags
  /// Per foot (left, right): the smallest margin [m] of the measured CoP to its sole rectangle's edges
  /// over the cycles the foot carried at least 15 % of the weight (negative: at an edge, the sensor's CoP
  /// outside the sole), and the share of those cycles with the CoP within 1 cm of an edge.
  double cop_margin_min_m[2] = {0, 0}, cop_near_edge_share[2] = {0, 0};
  /// The foot stabilizer, per foot (left, right): RMS of the measured CoP's distance to the desired one
  /// over the cycles it regulated the foot (planned contact, loaded), the largest height offset and
  /// tilt it commanded; and the early / late touchdowns it handled.
  double stabilizer_cop_error_rms_m[2] = {0, 0}, stabilizer_max_height_offset_m[2] = {0, 0},
         stabilizer_max_tilt_deg[2] = {0, 0};
  long early_touchdowns = 0, late_touchdowns = 0;
  std::string dcm_controller;         ///< "instantaneous" or "mpc" ([dcm_controller] type)
  control::ZmpStats zmp;             ///< the desired ZMP against the support polygon, and its chatter
  Percentiles mpc_qp_time_us;        ///< the DCM MPC's QP when solved in the loop (not on a worker)
  long mpc_solves = 0, mpc_failures = 0;  ///< the same; failures: cycles on the instantaneous fallback
  /// The [plant.pushes.*] that started during the run (name, start time [s]); in-process plant only.
  std::vector<std::pair<std::string, double>> pushes_applied;
};

/// Runs the scenario of `options.config`; throws io::ConfigError / model::ModelError on bad input.
WalkSummary runWalk(const WalkRunOptions& options);
/// Everything runWalk checks before it starts (tables, robot, controller, plant, scenario), without
/// running: throws io::ConfigError / model::ModelError as runWalk would.
void validateWalkConfig(const io::ConfigTable& root, const std::string& solver_override = {},
                        const std::filesystem::path& robot = {});

void writeSummaryJson(const WalkSummary& s, io::JsonWriter& w);
/// `key: {"p50": .., "p99": .., "max": ..}`, the layout of every percentile field in the summaries.
void writePercentilesJson(io::JsonWriter& w, const char* key, const Percentiles& p);

}  // namespace telewalk::runtime
