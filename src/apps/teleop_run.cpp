#include "apps/teleop_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "apps/qp_streams.hpp"
#include "apps/run_recorder.hpp"
#include "apps/view/live_view.hpp"
#include "solvers/qp_recording.hpp"
#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "model/stance.hpp"
#include "sim/simbody_plant.hpp"
#include "teleop/operator_source.hpp"
#include "teleop/treadmill_app.hpp"
#include "teleop/vr_retargeting.hpp"

namespace telewalk::apps {

namespace {

const std::initializer_list<std::string_view> kTeleopTables = {
    "robot", "sim", "solver", "whole_body_qp", "walking_controller", "walking", "planner", "feet", "dcm",
    "dcm_controller", "zmp_com_controller", "dcm_mpc", "link", "treadmill", "vr", "operator", "plant"};

struct LinkOptions {
  io::LinkLimits limits;
  double timeout_s = 0.25;         ///< no valid command for this long: stop walking, hands home
  double command_rate_hz = 20.0;   ///< treadmill goals are sent to the planner at this rate
};

LinkOptions linkOptions(const io::ConfigTable& root) {
  LinkOptions o;
  if (auto t = root.optionalTable("link")) {
    using io::Range;
    t->rejectUnknownKeys({"timeout_s", "max_age_s", "max_future_s", "max_user_speed_mps", "max_hand_distance_m",
                          "command_rate_hz"});
    o.timeout_s = t->getDouble("timeout_s", o.timeout_s, Range{0.02, 10});
    o.limits.max_age_s = t->getDouble("max_age_s", o.limits.max_age_s, Range{0.001, 10});
    o.limits.max_future_s = t->getDouble("max_future_s", o.limits.max_future_s, Range{0, 10});
    o.limits.max_user_speed_mps = t->getDouble("max_user_speed_mps", o.limits.max_user_speed_mps, Range::open(0, 10));
    o.limits.max_hand_distance_m = t->getDouble("max_hand_distance_m", o.limits.max_hand_distance_m, Range::open(0, 3));
    o.command_rate_hz = t->getDouble("command_rate_hz", o.command_rate_hz, Range{1, 1000});
  }
  return o;
}

teleop::ScriptedOperatorOptions scriptedOptions(const io::ConfigTable& root) {
  teleop::ScriptedOperatorOptions o;
  if (auto t = root.optionalTable("operator")) {
    using io::Range;
    t->rejectUnknownKeys({"rate_hz", "stand_s", "walk_speed_mps", "walk_s", "turn_deg", "turn_s", "second_walk_s",
                          "end_stand_s", "reach_amplitude_m", "reach_period_s", "head_turn_deg", "head_period_s", "seed"});
    o.rate_hz = t->getDouble("rate_hz", o.rate_hz, Range{1, 1000});
    o.stand_s = t->getDouble("stand_s", o.stand_s, Range{0, 60});
    o.walk_speed_mps = t->getDouble("walk_speed_mps", o.walk_speed_mps, Range{0, 3});
    o.walk_s = t->getDouble("walk_s", o.walk_s, Range{0, 600});
    o.turn_deg = t->getDouble("turn_deg", o.turn_deg, Range{-360, 360});
    o.turn_s = t->getDouble("turn_s", o.turn_s, Range{0.1, 600});
    o.second_walk_s = t->getDouble("second_walk_s", o.second_walk_s, Range{0, 600});
    o.end_stand_s = t->getDouble("end_stand_s", o.end_stand_s, Range{0, 600});
    o.reach_amplitude_m = t->getDouble("reach_amplitude_m", o.reach_amplitude_m, Range{0, 0.3});
    o.reach_period_s = t->getDouble("reach_period_s", o.reach_period_s, Range{0.2, 60});
    o.head_turn_deg = t->getDouble("head_turn_deg", o.head_turn_deg, Range{0, 80});
    o.head_period_s = t->getDouble("head_period_s", o.head_period_s, Range{0.2, 60});
    o.seed = static_cast<unsigned>(t->getInt("seed", o.seed, Range{0, 1e9}));
  }
  return o;
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

}  // namespace

OperatorRunSummary runOperator(const OperatorRunOptions& options) {
  const io::ConfigFile file = io::ConfigFile::load(options.config);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys(kTeleopTables);
  teleop::VrOptions vr_opt;
  if (auto t = root.optionalTable("vr")) vr_opt = teleop::VrOptions::fromConfig(*t);
  std::unique_ptr<teleop::OperatorSource> source;
  if (options.source == "scripted")
    source = std::make_unique<teleop::ScriptedOperator>(scriptedOptions(root));
  else if (options.source.rfind("tcp://", 0) == 0 || options.source.rfind("ipc://", 0) == 0)
    source = std::make_unique<teleop::LiveSource>(options.source);
  else
    source = std::make_unique<teleop::RecordedSession>(options.source);
  teleop::VrRetargeting vr(vr_opt);
  io::OperatorPublisher pub(options.address, options.server_key);
  OperatorRunSummary summary;
  const double dt = 1.0 / source->rateHz();
  const auto start = std::chrono::steady_clock::now();
  teleop::OperatorSample s;
  io::OperatorCommand c;
  c.session = pub.session();
  long k = 0;
  while (source->next(s)) {
    if (options.duration_s >= 0 && s.t_s > options.duration_s) break;
    std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(k) * dt));
    ++k;
    const teleop::RobotHandTargets& h = vr.update(s.vr, dt);
    c.type = s.emergency_stop ? io::OperatorMessageType::EmergencyStop : io::OperatorMessageType::Command;
    c.sequence = pub.nextSequence();
    c.timestamp_s = io::systemClockSeconds();
    c.user_speed_mps = s.user_speed_mps;
    c.user_yaw_rad = s.user_yaw_rad;
    c.H_T_left_hand = h.H_T_left;
    c.H_T_right_hand = h.H_T_right;
    c.head = h.neck;
    pub.publish(c);
    ++summary.published;
  }
  if (options.emergency_stop_at_end) {
    c.type = io::OperatorMessageType::EmergencyStop;
    for (int i = 0; i < 5; ++i) {
      c.sequence = pub.nextSequence();
      c.timestamp_s = io::systemClockSeconds();
      pub.publish(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  summary.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

RobotRunSummary runRobot(const RobotRunOptions& options) {
  const io::ConfigFile file = io::ConfigFile::load(options.config);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys(kTeleopTables);
  SimulatedRobotConfig cfg = SimulatedRobotConfig::load(root, options.solver_override);
  const model::RobotDescription& robot = cfg.robot;
  const control::WalkingControllerOptions& ctl_opt = cfg.controller;
  const sim::SimbodyPlantOptions& sim_opt = cfg.sim;
  const double period = cfg.period_s;
  const LinkOptions link_opt = linkOptions(root);
  teleop::TreadmillOptions tm_opt;
  if (auto t = root.optionalTable("treadmill")) tm_opt = teleop::TreadmillOptions::fromConfig(*t);
  teleop::VrOptions vr_opt;
  if (auto t = root.optionalTable("vr")) vr_opt = teleop::VrOptions::fromConfig(*t);
  std::unique_ptr<qp::QpSolver> solver = std::move(cfg.solver);
  std::optional<io::CurveKeys> keys;
  if (!options.key_file.empty()) keys = io::CurveKeys::load(options.key_file);

  RobotRunSummary out;
  WalkSummary& summary = out.walk;
  summary.solver = std::string(solver->name());
  summary.period_s = period;
  summary.has_goal = false;
  summary.robot = robot.name;
  summary.plant_profile = cfg.plant.profile.name;
  summary.base_estimator = estimation::sourceName(ctl_opt.base_estimator.source);
  summary.com_height_m = ctl_opt.layers.trajectory.dcm.com_height;
  summary.warnings = cfg.warnings;
  control::WalkingController controller(robot, ctl_opt, std::move(solver));
  std::optional<LiveView> view;
  if (options.view_port >= 0) view.emplace(options.view_port, robot, summary.solver);
  sim::SimbodyPlant plant(robot, sim_opt, cfg.plant);
  model::RobotData truth(robot.model);
  const Eigen::Isometry3d X_WB0 = model::basePoseFromFrame(robot.model, truth, robot.home_posture, robot.frames.left_sole,
                                                           Eigen::Isometry3d::Identity());
  plant.reset(X_WB0, robot.home_posture);
  summary.plant_mass_kg = plant.plantMass();
  summary.model_mass_kg = robot.model.totalMass();
  io::RobotMeasurement m;
  m.joint_positions.resize(robot.model.nJoints());
  m.joint_velocities.resize(robot.model.nJoints());
  plant.read(m);
  controller.reset(m);
  // The robot's head in the walking frame F at home: operator hand targets are head-relative (eq. 3).
  const Eigen::Isometry3d X_FW = controller.walkingFrame().inverse();
  const Eigen::Matrix3d R_F_head = (X_FW * model::framePose(robot.model, truth, robot.frames.head)).linear();
  const control::OperatorTargets home = controller.homeTargets();
  teleop::TreadmillApp treadmill(tm_opt);
  io::RobotCommandReceiver receiver(options.address, link_opt.limits, keys);

  RunRecorder rec(robot, static_cast<int>(std::ceil(options.duration_s / period)), !options.log.empty());
  rec.start(X_WB0, m.joint_positions);
  Eigen::VectorXd q_ref = robot.home_posture;
  const int max_cycles = static_cast<int>(std::ceil(options.duration_s / period));
  std::vector<double> latencies;
  latencies.reserve(max_cycles);
  std::unique_ptr<QpStreamRecorder> qp_recorder;  // preallocated: the loop only copies
  if (!options.record_qp.empty()) qp_recorder = std::make_unique<QpStreamRecorder>(controller, max_cycles);
  bool link_up = false, stopped_for_link = false, seen_operator = false;
  double last_goal_t = -1e9;
  std::uint64_t last_used_sequence = 0, last_used_session = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = 0; k < max_cycles; ++k) {
    // Real time: the operator is a person on a treadmill, not a simulation.
    std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(static_cast<double>(k) * period));
    plant.read(m);
    const double t = m.time_s;
    const double now = io::systemClockSeconds();
    receiver.poll(now);
    const auto& cmd = receiver.latest();
    const bool fresh = cmd && now - receiver.latestArrival() <= link_opt.timeout_s;
    const Eigen::Isometry3d X_WM = controller.midFeetFrame(t);
    control::OperatorTargets targets = home;
    if (receiver.emergencyStop()) {
      if (!out.emergency_stopped) controller.setCommand(trajectory::PlannerCommand::stop(), t);
      out.emergency_stopped = true;
    } else if (fresh) {
      seen_operator = true;
      link_up = true;
      stopped_for_link = false;
      if (t - last_goal_t >= 1.0 / link_opt.command_rate_hz) {
        last_goal_t = t;
        if (auto goal = treadmill.update(cmd->user_speed_mps, cmd->user_yaw_rad, yawOf(X_WM.linear()))) {
          if (goal->norm() > 1e-6)
            controller.setCommand(trajectory::PlannerCommand::goal(goal->x(), goal->y()), t);
          else if (!controller.isStanding(t))
            controller.setCommand(trajectory::PlannerCommand::stop(), t);
        }
      }
      // Hands: displacements from the VR home offsets, in the robot head's axes, on the robot's home hands.
      const Eigen::Vector3d dl = cmd->H_T_left_hand.translation() - vr_opt.left_hand_home_H;
      const Eigen::Vector3d dr = cmd->H_T_right_hand.translation() - vr_opt.right_hand_home_H;
      targets.X_F_left_hand.translation() += R_F_head * dl;
      targets.X_F_right_hand.translation() += R_F_head * dr;
      targets.X_F_left_hand.linear() = home.X_F_left_hand.linear() * cmd->H_T_left_hand.linear();
      targets.X_F_right_hand.linear() = home.X_F_right_hand.linear() * cmd->H_T_right_hand.linear();
      targets.R_neck = cmd->head.toRotationMatrix();
    } else if (link_up && !stopped_for_link) {
      // No valid command for timeout_s: stop at the next feasible step, hands home.
      controller.setCommand(trajectory::PlannerCommand::stop(), t);
      stopped_for_link = true;
      ++out.link_timeouts;
    }
    controller.setOperatorTargets(targets);
    controller.step(m, q_ref);
    if (view) view->publish(controller, plant.trueBasePose(), m.joint_positions, t);
    if (qp_recorder) qp_recorder->record(t);
    plant.writePositionReferences(q_ref);
    if (fresh && (cmd->sequence != last_used_sequence || cmd->session != last_used_session)) {
      latencies.push_back(1e3 * (io::systemClockSeconds() - cmd->timestamp_s));
      last_used_sequence = cmd->sequence;
      last_used_session = cmd->session;
    }
    rec.sample(controller.telemetry(), m, q_ref, plant.trueBasePose(), true);
    plant.waitForNextCycle();
    ++summary.cycles;
    if (plant.fallState().fallen) {
      summary.fell = true;
      summary.fall_time_s = plant.fallState().time_s;
      summary.fall_reason = plant.fallState().reason;
      break;
    }
    const bool idle = (seen_operator && !fresh) || receiver.emergencyStop();
    if (idle && controller.isStanding(t) && now - receiver.latestArrival() > options.idle_exit_s) {
      summary.scenario_completed = true;
      break;
    }
  }
  summary.simulated_s = plant.time();
  summary.real_time_factor = plant.time() > 0 ? plant.integrationWallSeconds() / plant.time() : 0;
  rec.finish(summary);
  if (!options.log.empty()) rec.writeLog(options.log);
  if (qp_recorder) {
    summary.qp_recorded = qp_recorder->recorded();
    summary.qp_record_dropped = qp_recorder->dropped();
    qp_recorder->write(options.record_qp.string(), summary.solver);
  }
  out.latency_ms = percentiles(latencies);
  out.link = receiver.stats();
  out.rejected_yaw_jumps = treadmill.rejectedJumps();
  return out;
}

void printRobotSummary(const RobotRunSummary& s) {
  printSummary(s.walk);
  fmt::print("  link                 received {}, accepted {}, dropped {} (", s.link.received, s.link.accepted,
             s.link.dropped_total());
  bool first = true;
  for (std::size_t i = 0; i < s.link.dropped.size(); ++i) {
    if (s.link.dropped[i] == 0) continue;
    fmt::print("{}{} {}", first ? "" : ", ", s.link.dropped[i], io::toString(static_cast<io::DropReason>(i)));
    first = false;
  }
  fmt::print("), {} operator session(s)\n", s.link.sessions);
  fmt::print("  latency              operator sample -> joint reference p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms\n",
             s.latency_ms.p50, s.latency_ms.p99, s.latency_ms.max);
  fmt::print("  safety               {} link timeout stop(s), emergency stop {}, {} rejected yaw jumps\n",
             s.link_timeouts, s.emergency_stopped ? "yes" : "no", s.rejected_yaw_jumps);
}

void writeRobotSummaryJson(const RobotRunSummary& s, io::JsonWriter& w) {
  w.beginObject();
  w.key("walk");
  writeSummaryJson(s.walk, w);
  w.key("link");
  w.beginObject();
  w.field("received", s.link.received);
  w.field("accepted", s.link.accepted);
  w.field("dropped", s.link.dropped_total());
  w.key("dropped_by_reason");
  w.beginObject();
  for (std::size_t i = 0; i < s.link.dropped.size(); ++i)
    w.field(io::toString(static_cast<io::DropReason>(i)), s.link.dropped[i]);
  w.endObject();
  w.field("sessions", s.link.sessions);
  w.endObject();
  w.key("latency_ms");
  w.beginObject();
  w.field("p50", s.latency_ms.p50);
  w.field("p99", s.latency_ms.p99);
  w.field("max", s.latency_ms.max);
  w.endObject();
  w.field("link_timeouts", s.link_timeouts);
  w.field("emergency_stopped", s.emergency_stopped);
  w.field("rejected_yaw_jumps", s.rejected_yaw_jumps);
  w.endObject();
}

}  // namespace telewalk::apps
