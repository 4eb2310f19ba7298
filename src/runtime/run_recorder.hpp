#pragma once
// What a run on the simulated robot measures and logs, cycle by cycle, for `walk`, `robot` and `demo`:
// tracking errors (CoM, feet, hands as in the paper's figure 3), steps, the distance walked by the true
// mid-feet point, QP and cycle times, and every signal for the .mat log. Buffers are preallocated for
// the run's maximum length, so sample() allocates nothing.
#include <Eigen/Geometry>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <array>
#include <vector>

#include "runtime/walk_run.hpp"
#include "control/walking_controller.hpp"
#include "runtime/control_worker.hpp"
#include "io/mat_log.hpp"
#include "model/kinematics.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/engine.hpp"
#include "sim/simbody_plant.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::runtime {

/// The parts of a simulated run every command configures the same way, from one file's root table:
/// [robot] description (or `robot_override`, a robot TOML, instead), the controller tables, [sim] (its
/// period follows walking.control_period_s) and [solver] (optionally overridden by name).
struct SimulatedRobotConfig {
  model::RobotDescription robot;
  control::WalkingControllerOptions controller;
  sim::SimbodyPlantOptions sim;
  sim::PlantSetup plant;  ///< [plant]: profile, terrain, pushes
  sim::CycleTimingOptions timing;  ///< [sim] timing: whether the simulated robot waits for the controller
  std::shared_ptr<const sim::CycleTimeProfile> timing_profile;  ///< [sim] timing_profile, loaded
  std::unique_ptr<qp::QpSolver> solver;
  double period_s = 0.01;
  /// [runtime] worker_thread: replanning and the DCM MPC on a second thread (runtime/control_worker.hpp).
  bool worker_thread = false;
  ControlWorkerOptions worker;        ///< [runtime] planning_lead_s
  std::vector<std::string> warnings;  ///< the robot's and the config's, for the run summary
  sim::EngineOptions engine;          ///< [sim] engine and [sim.mujoco]: which engine simulates the robot
  std::optional<DeployInfo> deploy;   ///< the config is a deploy bundle (its [deploy] table, checked)

  static SimulatedRobotConfig load(const io::ConfigTable& root, const std::string& solver_override,
                                   const std::filesystem::path& robot_override = {});
  /// A command line's `--timing MODE` over the config's [sim] timing (empty: none); throws
  /// io::ConfigError for an unknown mode, or "profile" without a profile in the config.
  void overrideTiming(const std::string& mode);
  /// A command line's `--whole-body velocity|torque` over the config's [whole_body] mode (empty: none).
  void overrideWholeBody(const std::string& mode);
  /// A command line's `--engine simbody|mujoco` over the config's [sim] engine (empty: none); throws
  /// io::ConfigError for an unknown engine or servo gains the engine's step cannot integrate.
  void overrideEngine(const std::string& name);
};

class RunRecorder {
 public:
  RunRecorder(const model::RobotDescription& robot, int max_cycles, bool with_log);

  /// The true state at the start (for the distance walked).
  void start(const Eigen::Isometry3d& X_WB_true, const Eigen::VectorXd& s);
  /// One cycle, after the controller's step. `track`: count this cycle in the tracking RMS.
  void sample(const control::ControllerTelemetry& tm, const io::RobotMeasurement& m, const Eigen::VectorXd& q_ref,
              const Eigen::Isometry3d& X_WB_true, bool track);
  /// The controller whose DCM layer the summary reports (ZMP statistics, the MPC's QP times); null: none.
  void setController(const control::WalkingController* controller) { controller_ = controller; }
  /// Fills the measured fields of `s` (RMS, steps, distance, QP and cycle statistics).
  void finish(WalkSummary& s) const;
  /// The operator's command this cycle (treadmill speed [m/s], heading [rad]); NaN: none.
  void setOperatorCommand(double speed_mps, double yaw_rad) { command_ << speed_mps, yaw_rad; }
  /// The walking frame F of this cycle (the controller's walkingFrame()), logged as walking_frame.
  void setWalkingFrame(const Eigen::Isometry3d& X_WF) { X_WF_ = X_WF; }
  /// Metadata written with the log (meta_* text variables).
  void setMetadata(const std::string& key, const std::string& value) { log_.setText("meta_" + key, value); }
  void writeLog(const std::filesystem::path& path) const { log_.write(path); }
  /// The log with the run's metadata: solver, config, telewalk version, plant profile, robot interface.
  void writeLog(const std::filesystem::path& path, const WalkSummary& s, const std::filesystem::path& config);

 private:
  Eigen::Vector2d trueMidFeet(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s);

  const model::RobotDescription& robot_;
  model::RobotData truth_;
  io::MatLog log_;
  bool with_log_;
  std::vector<double> qp_times_us_, cycle_times_us_, mpc_times_us_;
  const control::WalkingController* controller_ = nullptr;
  long mpc_failures_ = 0;
  double sq_com_ = 0, sq_feet_ = 0, sq_hand_p_[2] = {0, 0}, sq_hand_r_[2] = {0, 0};
  long n_track_ = 0, solves_ = 0, failures_ = 0, with_inequalities_ = 0;
  int max_inequalities_ = 0;
  std::array<long, 129> inequality_histogram_{};  // solves per active-inequality count (128: 128 or more)
  double torque_ratio_max_ = 0, friction_ratio_max_ = 0;
  int steps_ = 0;
  bool was_contact_[2] = {true, true};
  double distance_ = 0;
  double drift_final_ = 0, drift_max_ = 0;
  long sensor_switches_ = 0, plan_switches_ = 0;
  double cop_margin_min_[2] = {1e9, 1e9};
  long cop_loaded_[2] = {0, 0}, cop_near_edge_[2] = {0, 0};
  // The foot stabilizer: CoP error over regulated cycles, largest corrections, touchdowns.
  double sq_cop_err_[2] = {0, 0}, max_height_offset_[2] = {0, 0}, max_tilt_[2] = {0, 0};
  long n_regulated_[2] = {0, 0}, early_touchdowns_ = 0, late_touchdowns_ = 0;
  Eigen::Vector2d last_mid_ = Eigen::Vector2d::Zero();
  int L_t, L_com, L_comd, L_dcm, L_dcmd, L_zmp, L_zmpd, L_lf, L_lfd, L_rf, L_rfd, L_contact, L_lh, L_lhd, L_rh, L_rhd,
      L_q, L_qr, L_qpt, L_qpi, L_qps, L_cyc, L_base, L_base_est, L_sensor_contact, L_lfo, L_lfod, L_rfo, L_rfod, L_cmd, L_wf,
      L_lw, L_rw, L_stab, L_cop;
  Eigen::Isometry3d X_WF_ = Eigen::Isometry3d::Identity();
  Eigen::Vector2d command_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// Median, 99th percentile and maximum.
Percentiles percentiles(std::vector<double> v);

}  // namespace telewalk::runtime
