#include "runtime/walk_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "runtime/qp_streams.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/live_view.hpp"
#include "runtime/control_session.hpp"
#include "solvers/qp_recording.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::runtime {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadToDeg = 180.0 / kPi;

struct Scenario {
  double stand_s = 1.0;
  std::vector<ScenarioStep> steps;
  double replan_interval_s = 1.0;
  double turn_rate_radps = 0.2;
  double rehorizon_distance_m = 0.4;
  double turn_tolerance_rad = 3.0 * kPi / 180;
  double hand_amplitude_m = 0.05;
  double hand_period_s = 4.0;
  double settle_s = 1.0;
  double max_duration_s = 60.0;
  /// The script ran to its end but the true robot ended farther than this from its plan: the controller
  /// did not make it walk (e.g. a solver far slower than the period), so the run is not completed.
  double max_plan_error_m = 0.25;  // walk.toml ends 0.085 m from its plan (slip, turn); a robot that stood still ~ the walk

  /// Stand 1 s, walk 0.5 m, stop: what `walk` does with a config that has no [scenario].
  static Scenario standard() {
    Scenario s;
    s.steps = {{ScenarioStep::Kind::Walk, 0.5}, {ScenarioStep::Kind::Stop, 0}};
    s.max_duration_s = 30;
    return s;
  }

  static Scenario fromConfig(const io::ConfigTable& t) {
    using io::Range;
    t.rejectUnknownKeys({"stand_s", "sequence", "replan_interval_s", "turn_rate_deg_s", "rehorizon_distance_m",
                         "turn_tolerance_deg", "hand_amplitude_m", "hand_period_s", "settle_s", "max_duration_s", "max_plan_error_m"});
    Scenario s;
    s.stand_s = t.getDouble("stand_s", s.stand_s, Range{0, 60});
    const auto seq = t.getStringArray("sequence");
    for (std::size_t i = 0; i < seq.size(); ++i) {
      std::istringstream in(seq[i]);
      std::string kind;
      double amount = 0;
      in >> kind;
      ScenarioStep step;
      const std::string key = fmt::format("sequence[{}]", i);
      if (kind == "stop") {
        step.kind = ScenarioStep::Kind::Stop;
      } else if ((kind == "walk" || kind == "turn") && (in >> amount) && std::isfinite(amount)) {
        step.kind = kind == "walk" ? ScenarioStep::Kind::Walk : ScenarioStep::Kind::Turn;
        step.amount = kind == "walk" ? amount : amount * kPi / 180;
        if (kind == "walk" && !(amount > 0 && amount <= 20)) t.fail("sequence", fmt::format("{}: walk distance must be in (0, 20] m", key));
        if (kind == "turn" && !(std::abs(amount) <= 360)) t.fail("sequence", fmt::format("{}: turn must be within +-360 deg", key));
      } else {
        t.fail("sequence", fmt::format("{}: expected \"walk <m>\", \"turn <deg>\" or \"stop\", got \"{}\"", key, seq[i]));
      }
      s.steps.push_back(step);
    }
    s.replan_interval_s = t.getDouble("replan_interval_s", s.replan_interval_s, Range{0.05, 10});
    s.turn_rate_radps = t.getDouble("turn_rate_deg_s", s.turn_rate_radps * kRadToDeg, Range{1, 90}) / kRadToDeg;
    s.rehorizon_distance_m = t.getDouble("rehorizon_distance_m", s.rehorizon_distance_m, Range{0.05, 10});
    s.turn_tolerance_rad = t.getDouble("turn_tolerance_deg", s.turn_tolerance_rad * kRadToDeg, Range{0.1, 45}) / kRadToDeg;
    s.hand_amplitude_m = t.getDouble("hand_amplitude_m", s.hand_amplitude_m, Range{0, 0.2});
    s.hand_period_s = t.getDouble("hand_period_s", s.hand_period_s, Range{0.2, 60});
    s.settle_s = t.getDouble("settle_s", s.settle_s, Range{0, 60});
    s.max_duration_s = t.getDouble("max_duration_s", s.max_duration_s, Range{0.1, 3600});
    s.max_plan_error_m = t.getDouble("max_plan_error_m", s.max_plan_error_m, Range{0.01, 10});
    return s;
  }
};

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Isometry3d planar(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() << x, y, 0;
  return X;
}

double wrap(double a) { return std::remainder(a, 2 * kPi); }

}  // namespace

namespace {
void rejectUnknownWalkTables(const io::ConfigTable& root) {
  root.rejectUnknownKeys({"robot", "sim", "solver", "whole_body", "whole_body_qp", "whole_body_torque", "walking_controller", "walking", "planner", "feet",
                          "dcm", "dcm_controller", "zmp_com_controller", "dcm_mpc", "scenario", "deploy", "plant", "runtime"});
}
}  // namespace

void validateWalkConfig(const io::ConfigTable& root, const std::string& solver_override,
                        const std::filesystem::path& robot) {
  rejectUnknownWalkTables(root);
  (void)SimulatedRobotConfig::load(root, solver_override, robot);
  if (const auto t = root.optionalTable("scenario")) (void)Scenario::fromConfig(*t);
}

WalkSummary runWalk(const WalkRunOptions& options) {
  const io::ConfigFile file = io::ConfigFile::load(options.config);
  const io::ConfigTable root = file.root();
  rejectUnknownWalkTables(root);
  SimulatedRobotConfig cfg = SimulatedRobotConfig::load(root, options.solver_override, options.robot);
  const model::RobotDescription& robot = cfg.robot;
  const control::WalkingControllerOptions& ctl_opt = cfg.controller;
  const double period = cfg.period_s;
  // A config without [scenario] (a deploy bundle configures the controller only) walks the default one.
  const auto scenario_table = root.optionalTable("scenario");
  const Scenario scenario = scenario_table ? Scenario::fromConfig(*scenario_table) : Scenario::standard();
  cfg.overrideTiming(options.timing_override);
  cfg.overrideWholeBody(options.whole_body_override);
  cfg.overrideEngine(options.engine_override);
  if (!options.write_timing_profile.empty() && (options.connection.remote() || cfg.timing.mode != sim::TimingMode::Measured))
    throw std::invalid_argument("--write-timing-profile needs a measured run on the in-process robot ([sim] timing = "
                                "\"measured\", no --connect)");
  const int max_cycles = static_cast<int>(std::ceil(scenario.max_duration_s / period));
  ControlSession session(cfg, options.connection, max_cycles);
  WalkSummary summary = session.startSummary();
  control::WalkingController& controller = session.controller();
  io::RobotInterface& robot_if = session.robotInterface();
  io::RobotMeasurement& m = session.measurement();
  std::optional<LiveView> view;
  if (options.view_port >= 0) view.emplace(options.view_port, robot, summary.solver);
  model::RobotData truth(robot.model);
  const Eigen::Isometry3d X_WB0 = session.startBasePose();
  // The cycle's command: position references (velocity layer) or a torque command (torque layer).
  control::JointCommand command;
  command.resize(robot.model.nJoints());
  command.position = robot.home_posture;
  const Eigen::VectorXd& q_ref = command.position;

  std::vector<double> record_times;
  // --record-qp: slots for every cycle preallocated here; the loop only copies, files come after.
  std::unique_ptr<QpStreamRecorder> recorder;
  if (!options.record_qp.empty()) {
    recorder = std::make_unique<QpStreamRecorder>(controller, max_cycles);
    record_times.reserve(max_cycles);
  }
  RunRecorder rec(robot, max_cycles, !options.log.empty());
  rec.start(X_WB0, m.joint_positions);
  rec.setController(&controller);

  // The goal of the whole sequence, composed from the start mid-feet frame.
  const Eigen::Isometry3d X_W_start = controller.midFeetFrame(m.time_s);
  const double start_time_s = m.time_s;
  Eigen::Isometry3d X_W_goal = X_W_start;
  for (const auto& st : scenario.steps) {
    if (st.kind == ScenarioStep::Kind::Walk) X_W_goal = X_W_goal * planar(st.amount, 0, 0);
    if (st.kind == ScenarioStep::Kind::Turn) X_W_goal = X_W_goal * planar(0, 0, st.amount);
  }
  const Eigen::Vector2d ref_point = ctl_opt.layers.trajectory.planner.reference_point;

  std::size_t phase = 0;
  bool phase_started = false;
  Eigen::Isometry3d X_W_target = X_W_start;
  double last_command_t = -1e9, done_t = -1;
  int turn_commands = 0;
  const control::OperatorTargets home = controller.homeTargets();

  RobotLossGuard loss(options.connection, summary);
  // The loop's real-time settings and the worker thread, as configured (undone with the session).
  session.startThreads(options.realtime, summary);
  // --pace: the wall time each cycle's start is due at (the wait is outside the cycle's computation,
  // so time-true timing measures the controller alone).
  summary.pace = options.pace;
  const auto pace_origin = std::chrono::steady_clock::now();
  double pace_origin_t = -1;
  for (int k = 0; k < max_cycles; ++k) {
    if (options.pace > 0 && pace_origin_t >= 0) {
      const auto due = pace_origin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                         std::chrono::duration<double>((m.time_s - pace_origin_t) / options.pace));
      std::this_thread::sleep_until(due);
    }
    if (!session.read()) {
      // The robot is silent (remote only): hold (no step, no new references) until it is back.
      if (loss.lost()) break;
      continue;
    }
    loss.back();
    const double t = m.time_s;
    if (pace_origin_t < 0) pace_origin_t = t;
    // Time-true overruns make a cycle span several periods: the scenario's length is simulated time.
    if (t - start_time_s >= scenario.max_duration_s) break;
    // The view's e-stop button (POST /estop): the scripted walk stops at the next feasible step and
    // the run ends as not completed once the robot stands.
    if (view && view->estopRequested() && !summary.emergency_stopped) {
      summary.emergency_stopped = true;
      controller.setCommand(trajectory::PlannerCommand::stop(), t);
      phase = scenario.steps.size();  // no further phase: done once standing, completion refused below
    }
    // Scenario: one phase at a time, re-sending walk goals as the plan's horizon runs out.
    if (t >= scenario.stand_s && phase < scenario.steps.size()) {
      const ScenarioStep& st = scenario.steps[phase];
      const Eigen::Isometry3d X_WM = controller.midFeetFrame(t);
      if (!phase_started) {
        phase_started = true;
        last_command_t = -1e9;
        turn_commands = 0;
        X_W_target = st.kind == ScenarioStep::Kind::Walk ? X_WM * planar(st.amount, 0, 0)
                     : st.kind == ScenarioStep::Kind::Turn ? X_WM * planar(0, 0, st.amount)
                                                           : X_WM;
      }
      const Eigen::Vector3d to_target = X_WM.inverse() * X_W_target.translation();
      const double yaw_left = wrap(yawOf(X_W_target.linear()) - yawOf(X_WM.linear()));
      const bool standing = controller.isStanding(t) && !controller.trajectory().hasPendingPlan();
      bool done = false;
      if (st.kind == ScenarioStep::Kind::Walk) {
        // Goals are re-sent while far (a plan covers planner.horizon_s only); near the target the
        // last plan is left to finish, since a goal behind the unicycle's point would turn the robot.
        const bool far = to_target.head<2>().norm() > scenario.rehorizon_distance_m;
        if ((last_command_t < 0 || far) && t - last_command_t >= scenario.replan_interval_s) {
          // In the world frame: the plan starts at a merge point ahead of X_WM, and a goal relative to
          // X_WM would land that far past the target.
          const Eigen::Vector3d goal_W = X_W_target.translation() + X_WM.linear() * Eigen::Vector3d(ref_point.x(), ref_point.y(), 0.0);
          controller.setCommand(trajectory::PlannerCommand::goalInWorld(goal_W.x(), goal_W.y()), t);
          last_command_t = t;
        }
        done = standing && !far && last_command_t >= 0 && t - last_command_t > period;
      } else if (st.kind == ScenarioStep::Kind::Turn) {
        // One turn in place, and at most two corrections of what is left once standing.
        if (standing && std::abs(yaw_left) >= scenario.turn_tolerance_rad && turn_commands < 3 &&
            t - last_command_t > period) {
          const double w = std::copysign(scenario.turn_rate_radps, yaw_left);
          controller.setCommand(trajectory::PlannerCommand::velocity(0.0, w, std::abs(yaw_left) / scenario.turn_rate_radps), t);
          last_command_t = t;
          ++turn_commands;
        }
        done = standing && t - last_command_t > period && (std::abs(yaw_left) < scenario.turn_tolerance_rad || turn_commands >= 3);
      } else {
        if (last_command_t < -1e8) {  // once, at the start of the phase
          controller.setCommand(trajectory::PlannerCommand::stop(), t);
          last_command_t = t;
        }
        done = standing && t - last_command_t > period;
      }
      if (done) {
        ++phase;
        phase_started = false;
      }
    }
    if (phase >= scenario.steps.size() && done_t < 0 && (!summary.emergency_stopped || controller.isStanding(t))) done_t = t;
    if (done_t >= 0 && t - done_t >= scenario.settle_s) {
      summary.scenario_completed = true;
      break;
    }
    // The scripted reaching motion: a sinusoid of hand_amplitude_m on each axis, phase-shifted.
    control::OperatorTargets targets = home;
    if (t >= scenario.stand_s && done_t < 0) {
      // Amplitude ramps in over the first period so the targets start without a jump.
      const double tau = t - scenario.stand_s, w = 2 * kPi / scenario.hand_period_s;
      const double ramp = std::min(1.0, tau / scenario.hand_period_s), ramp_rate = tau < scenario.hand_period_s ? 1.0 / scenario.hand_period_s : 0.0;
      const Eigen::Vector3d phase(0, 2 * kPi / 3, 4 * kPi / 3);
      Eigen::Vector3d d, v;
      for (int i = 0; i < 3; ++i) {
        d[i] = scenario.hand_amplitude_m * ramp * std::sin(w * tau + phase[i]);
        v[i] = scenario.hand_amplitude_m * (ramp_rate * std::sin(w * tau + phase[i]) + ramp * w * std::cos(w * tau + phase[i]));
      }
      const Eigen::Vector3d mirror(1, -1, 1);
      targets.X_F_left_hand.translation() += d;
      targets.X_F_right_hand.translation() += d.cwiseProduct(mirror);
      targets.V_F_left_hand.head<3>() = v;
      targets.V_F_right_hand.head<3>() = v.cwiseProduct(mirror);
    }
    controller.setOperatorTargets(targets);

    controller.step(m, command);
    if (view) view->publish(controller, session.trueBasePose(), m.joint_positions, t);
    if (recorder) {
      const auto r0 = std::chrono::steady_clock::now();
      recorder->record(t);
      record_times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - r0).count());
    }
    command.sendTo(robot_if);
    rec.setWalkingFrame(controller.walkingFrame());
    rec.sample(controller.telemetry(), m, q_ref, session.trueBasePose(), t >= scenario.stand_s);
    robot_if.waitForNextCycle();
    ++summary.cycles;
    if (session.fallen(&summary.fall_time_s, &summary.fall_reason)) {
      summary.fell = true;
      break;
    }
  }
  session.stopWorker(summary);
  summary.simulated_s = session.simulatedSeconds();
  summary.real_time_factor = session.realTimeFactor();
  rec.finish(summary);
  if (session.plant()) {
    for (const auto& p : session.plant()->appliedPushes()) summary.pushes_applied.emplace_back(p.name, p.time_s);
    // A push scheduled after the run's end, or whose support phase never came, is said, not dropped.
    for (const sim::PushOptions& push : cfg.plant.pushes)
      if (std::none_of(summary.pushes_applied.begin(), summary.pushes_applied.end(),
                       [&](const auto& applied) { return applied.first == push.name; }))
        summary.warnings.push_back(fmt::format(
            "push '{}' (from {:g} s{}) was never applied: the run ended at {:.2f} s simulated", push.name, push.time_s,
            push.at_phase == sim::PushOptions::Phase::Single   ? ", at a single support"
            : push.at_phase == sim::PushOptions::Phase::Double ? ", at a double support"
                                                               : "",
            summary.simulated_s));
    const sim::FootSlip& slip = session.plant()->footSlip();
    summary.foot_slip_path_m = slip.path_m[0] + slip.path_m[1];
    summary.foot_slip_net_m = (slip.net_W[0] + slip.net_W[1]).norm();
  }
  reportRobotLink(session, summary);
  reportTiming(session, summary, options.write_timing_profile);
  // Final pose error of the true robot's mid-feet frame against the sequence's goal.
  if (session.plant()) robot_if.read(m);
  model::forwardKinematics(robot.model, truth, session.trueBasePose(), m.joint_positions);
  const Eigen::Isometry3d L = model::framePose(robot.model, truth, robot.frames.left_sole);
  const Eigen::Isometry3d R = model::framePose(robot.model, truth, robot.frames.right_sole);
  const double yl = yawOf(L.linear()), yr = yawOf(R.linear());
  const Eigen::Vector2d mid = 0.5 * (L.translation() + R.translation()).head<2>();
  const double ymid = yr + 0.5 * wrap(yl - yr);
  summary.final_true_base_W = session.trueBasePose().translation();
  summary.final_mid_feet_W << mid.x(), mid.y(), ymid;
  summary.final_position_error_m = (mid - X_W_goal.translation().head<2>()).norm();
  summary.final_yaw_error_deg = std::abs(wrap(ymid - yawOf(X_W_goal.linear()))) * kRadToDeg;
  // A controller that failed is never a completed run: most QPs unsolved (references held), or an e-stop.
  if (summary.scenario_completed && summary.qp_solves > 0 && 2 * summary.qp_failures > summary.qp_solves) {
    summary.scenario_completed = false;
    summary.warnings.push_back(fmt::format("not completed: {} of {} whole-body QPs failed (references held)",
                                           summary.qp_failures, summary.qp_solves));
  }
  if (summary.emergency_stopped) {
    summary.scenario_completed = false;
    summary.warnings.push_back("not completed: stopped by the view's emergency stop");
  }
  // The script's end is the plan's: the true robot must have followed it for the run to count.
  summary.plan_final_error_m = (mid - controller.midFeetFrame(m.time_s).translation().head<2>()).norm();
  if (summary.scenario_completed && summary.plan_final_error_m > scenario.max_plan_error_m) {
    summary.scenario_completed = false;
    summary.warnings.push_back(fmt::format("not completed: the script ended but the robot is {:.3f} m from its plan "
                                           "(more than [scenario] max_plan_error_m = {:g} m): the controller did not "
                                           "make it walk", summary.plan_final_error_m, scenario.max_plan_error_m));
  }
  if (!options.log.empty()) rec.writeLog(options.log, summary, options.config);
  if (recorder) {
    summary.record_copy_us = percentiles(record_times);
    summary.qp_recorded = recorder->recorded();
    summary.qp_record_dropped = recorder->dropped();
    recorder->write(options.record_qp.string(), summary.solver);
  }
  return summary;
}

void writePercentilesJson(io::JsonWriter& w, const char* key, const Percentiles& p) {
  w.key(key);
  w.beginObject();
  w.field("p50", p.p50);
  w.field("p99", p.p99);
  w.field("max", p.max);
  w.endObject();
}

void writeSummaryJson(const WalkSummary& s, io::JsonWriter& w) {
  w.beginObject();
  w.field("telewalk_version", telewalkVersion());
  w.field("solver", s.solver);
  w.field("whole_body_mode", s.whole_body_mode);
  w.field("robot", s.robot);
  w.field("com_height_m", s.com_height_m);
  w.field("plant_profile", s.plant_profile);
  if (!s.engine.empty()) w.field("engine", s.engine);
  w.field("base_estimator", s.base_estimator);
  w.field("plant_mass_kg", s.plant_mass_kg);
  w.field("model_mass_kg", s.model_mass_kg);
  if (s.deploy) {  // a deploy bundle ran: which, and what checked it
    w.key("deploy_bundle");
    w.beginObject();
    w.field("path", s.deploy->bundle.string());
    w.field("solver", s.deploy->solver);
    w.field("telewalk_version", s.deploy->telewalk_version);
    w.field("cpu", s.deploy->cpu);
    w.field("checked_utc", s.deploy->written_utc);
    w.field("period_s", s.deploy->period_s);
    w.endObject();
  }
  w.key("warnings");
  w.beginArray();
  for (const std::string& x : s.warnings) w.value(x);
  w.endArray();
  w.field("fell", s.fell);
  if (s.fell) {
    w.field("fall_time_s", s.fall_time_s);
    w.field("fall_reason", s.fall_reason);
  } else {
    w.key("fall_time_s");
    w.null();
  }
  w.field("scenario_completed", s.scenario_completed);
  w.field("emergency_stopped", s.emergency_stopped);
  w.field("simulated_s", s.simulated_s);
  w.field("cycles", s.cycles);
  w.field("period_s", s.period_s);
  w.field("distance_walked_m", s.distance_walked_m);
  if (s.has_goal) {
    w.field("final_position_error_m", s.final_position_error_m);
    w.field("final_yaw_error_deg", s.final_yaw_error_deg);
    w.field("plan_final_error_m", s.plan_final_error_m);
  }
  w.field("steps", s.steps);
  w.field("estimate_drift_final_m", s.estimate_drift_final_m);
  w.field("estimate_drift_max_m", s.estimate_drift_max_m);
  w.field("foot_slip_path_m", s.foot_slip_path_m);
  w.field("foot_slip_net_m", s.foot_slip_net_m);
  w.field("sensor_contact_switches", s.sensor_contact_switches);
  w.field("plan_contact_switches", s.plan_contact_switches);
  w.field("left_cop_margin_min_m", s.cop_margin_min_m[0]);
  w.field("right_cop_margin_min_m", s.cop_margin_min_m[1]);
  w.field("left_cop_near_edge_share", s.cop_near_edge_share[0]);
  w.field("right_cop_near_edge_share", s.cop_near_edge_share[1]);
  w.field("left_stabilizer_cop_error_rms_m", s.stabilizer_cop_error_rms_m[0]);
  w.field("right_stabilizer_cop_error_rms_m", s.stabilizer_cop_error_rms_m[1]);
  w.field("left_stabilizer_max_height_offset_m", s.stabilizer_max_height_offset_m[0]);
  w.field("right_stabilizer_max_height_offset_m", s.stabilizer_max_height_offset_m[1]);
  w.field("left_stabilizer_max_tilt_deg", s.stabilizer_max_tilt_deg[0]);
  w.field("right_stabilizer_max_tilt_deg", s.stabilizer_max_tilt_deg[1]);
  w.field("early_touchdowns", s.early_touchdowns);
  w.field("late_touchdowns", s.late_touchdowns);
  w.key("pushes_applied");
  w.beginArray();
  for (const auto& [name, time_s] : s.pushes_applied) {
    w.beginObject();
    w.field("name", name);
    w.field("time_s", time_s);
    w.endObject();
  }
  w.endArray();
  w.field("com_rms_m", s.com_rms_m);
  w.field("feet_rms_m", s.feet_rms_m);
  w.field("left_hand_position_rms_m", s.hand_position_rms_m[0]);
  w.field("left_hand_orientation_rms_deg", s.hand_orientation_rms_deg[0]);
  w.field("right_hand_position_rms_m", s.hand_position_rms_m[1]);
  w.field("right_hand_orientation_rms_deg", s.hand_orientation_rms_deg[1]);
  writePercentilesJson(w, "qp_solve_time_us", s.qp_time_us);
  w.field("qp_solves", s.qp_solves);
  w.field("qp_failures", s.qp_failures);
  w.field("qp_with_active_inequalities", s.qp_with_active_inequalities);
  w.field("qp_max_active_inequalities", static_cast<long>(s.qp_max_active_inequalities));
  w.field("qp_median_active_inequalities", static_cast<long>(s.qp_median_active_inequalities));
  w.field("torque_limit_ratio_max", s.torque_limit_ratio_max);
  w.field("friction_ratio_max", s.friction_ratio_max);
  writePercentilesJson(w, "cycle_time_us", s.cycle_time_us);
  w.key("timing");
  w.beginObject();
  w.field("mode", s.timing.mode);
  w.field("deadline_policy", s.timing.deadline_policy);
  w.field("cpu_scale", s.timing.cpu_scale);
  w.field("cycles", s.timing.cycles);
  w.field("deadline_misses", s.timing.deadline_misses);
  w.field("missed_boundaries", s.timing.missed_boundaries);
  w.field("dropped_references", s.timing.dropped_references);
  w.field("paced_to_wall_clock", s.timing.paced_to_wall_clock);
  w.field("pace", s.pace);
  if (s.timing.paced_to_wall_clock) w.field("behind_wall_clock", s.timing.behind_wall_clock);
  writePercentilesJson(w, "computation_ms", s.timing.computation_ms);
  writePercentilesJson(w, "measurement_to_reference_ms", s.timing.delay_ms);
  w.endObject();
  w.field("dcm_controller", s.dcm_controller);
  w.key("zmp");
  w.beginObject();
  w.field("cycles", s.zmp.cycles);
  w.field("clipped_cycles", s.zmp.clipped_cycles);
  w.field("max_clip_m", s.zmp.max_clip_m);
  w.field("max_violation_m", s.zmp.max_violation_m);
  w.field("max_step_m", s.zmp.max_step_m);
  w.field("t_max_step_s", s.zmp.t_max_step_s);
  w.field("rms_step_m", s.zmp.rms_step_m);
  w.field("max_step_switch_m", s.zmp.max_step_switch_m);
  w.endObject();
  if (s.mpc_solves > 0) {
    writePercentilesJson(w, "mpc_qp_solve_time_us", s.mpc_qp_time_us);
    w.field("mpc_qp_solves", s.mpc_solves);
    w.field("mpc_qp_failures", s.mpc_failures);
  }
  w.field("real_time_factor", s.real_time_factor);
  w.field("robot_interface", s.robot_interface);
  if (!s.realtime_settings.empty()) w.field("realtime_settings", s.realtime_settings);
  if (s.worker_thread) writeWorkerJson(w, "worker_thread", s.worker, s.worker_settings);
  if (s.remote) {
    w.key("robot_link");
    w.beginObject();
    w.field("lost", s.robot_lost);
    w.field("losses", s.robot_losses);
    w.field("missed_cycles", s.robot_missed_cycles);
    if (s.robot_late_cycles >= 0) w.field("robot_late_cycles", s.robot_late_cycles);
    else {
      w.key("robot_late_cycles");
      w.null();
    }
    w.field("refused_messages", s.protocol_refused);
    writePercentilesJson(w, "measurement_to_reference_ms", s.robot_latency_ms);
    w.endObject();
  }
  if (s.qp_recorded > 0 || s.qp_record_dropped > 0) {
    w.field("qp_recorded", s.qp_recorded);
    w.field("qp_record_dropped", s.qp_record_dropped);
    writePercentilesJson(w, "record_copy_time_us", s.record_copy_us);
  }
  w.endObject();
}

}  // namespace telewalk::runtime
