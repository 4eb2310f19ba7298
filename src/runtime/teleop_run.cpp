#include "runtime/teleop_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "runtime/qp_streams.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/live_view.hpp"
#include "solvers/qp_recording.hpp"
#include "control/solver_config.hpp"
#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "io/curve_auth.hpp"
#include "io/json_writer.hpp"
#include "io/robot_state_link.hpp"
#include "model/kinematics.hpp"
#include "runtime/control_session.hpp"
#include "teleop/operator_source.hpp"
#include "teleop/treadmill_app.hpp"
#include "teleop/vr_retargeting.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::runtime {

namespace {

const std::initializer_list<std::string_view> kTeleopTables = {
    "robot", "sim", "solver", "whole_body", "whole_body_qp", "whole_body_torque", "walking_controller", "walking",
    "planner", "feet", "dcm",
    "dcm_controller", "zmp_com_controller", "dcm_mpc", "link", "treadmill", "vr", "operator", "deploy", "plant", "runtime"};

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

/// One operator sample and its retargeted hands as the link's command (sequence and timestamp are the caller's).
void fillCommand(const teleop::OperatorSample& s, const teleop::RobotHandTargets& h, io::OperatorCommand& c) {
  c.type = s.emergency_stop ? io::OperatorMessageType::EmergencyStop : io::OperatorMessageType::Command;
  c.user_speed_mps = s.user_speed_mps;
  c.user_yaw_rad = s.user_yaw_rad;
  c.H_T_left_hand = h.H_T_left;
  c.H_T_right_hand = h.H_T_right;
  c.head = h.neck;
}

/// The scripted operator in the robot's process, on simulated time (RobotRunOptions::operator_clock
/// "sim"): every sample due by the simulated instant goes through the VR application, is encoded as
/// the wire message and handed to the receiver's own checks, stamped with the sample's simulated time.
/// Its session id starts at simulated time 0, so the receiver's future-session check holds on that clock.
class SimClockOperator {
 public:
  SimClockOperator(const teleop::ScriptedOperatorOptions& script, const teleop::VrOptions& vr)
      : source_(script), vr_(vr), dt_s_(1.0 / source_.rateHz()) {
    command_.session = io::makeSessionId(0.0, 1);
    has_next_ = source_.next(next_);
  }
  /// Delivers the samples with t_s <= now_s (no allocation: fixed message buffer).
  void deliver(double now_s, io::RobotCommandReceiver& receiver) {
    while (has_next_ && next_.t_s <= now_s) {
      fillCommand(next_, vr_.update(next_.vr, dt_s_), command_);
      command_.sequence = ++sequence_;
      command_.timestamp_s = next_.t_s;
      io::encode(command_, buffer_);
      (void)receiver.accept(buffer_.data(), buffer_.size(), now_s);
      has_next_ = source_.next(next_);
    }
  }

 private:
  teleop::ScriptedOperator source_;
  teleop::VrRetargeting vr_;
  double dt_s_;
  teleop::OperatorSample next_;
  bool has_next_ = false;
  io::OperatorCommand command_;
  std::uint64_t sequence_ = 0;
  io::MessageBuffer buffer_{};
};

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }
double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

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
  std::optional<io::CurveKeys> mine;
  if (!options.key_file.empty()) mine = io::CurveKeys::load(options.key_file);
  io::OperatorPublisher pub(options.address, options.server_key, mine);
  OperatorRunSummary summary;
  std::optional<io::RobotStateReceiver> robot_state;
  try {
    robot_state.emplace(options.address, options.server_key, mine);
  } catch (const std::invalid_argument&) {
    // not tcp://host:port: no state channel; the summary then says the robot never answered
  }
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
    fillCommand(s, vr.update(s.vr, dt), c);
    c.sequence = pub.nextSequence();
    c.timestamp_s = io::systemClockSeconds();
    pub.publish(c);
    ++summary.published;
    if (robot_state) robot_state->poll(io::systemClockSeconds());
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
  if (robot_state) {
    // The robot's last word: its final states follow within a few of its cycles.
    for (int i = 0; i < 25; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      robot_state->poll(io::systemClockSeconds());
    }
    summary.robot_states = robot_state->received();
    summary.robot_states_refused = robot_state->refused();
    if (const auto& st = robot_state->latest()) {
      summary.robot_received = static_cast<long>(st->received);
      summary.robot_accepted = static_cast<long>(st->accepted);
      summary.robot_dropped = static_cast<long>(st->dropped);
      summary.robot_safety = io::toString(st->safety);
    }
    summary.round_trip_ms = percentiles(robot_state->roundTripsMs());
  }
  return summary;
}

RobotRunSummary runRobot(const RobotRunOptions& options) {
  const io::ConfigFile file = io::ConfigFile::load(options.config);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys(kTeleopTables);
  SimulatedRobotConfig cfg = SimulatedRobotConfig::load(root, options.solver_override);
  const model::RobotDescription& robot = cfg.robot;
  const double period = cfg.period_s;
  const LinkOptions link_opt = linkOptions(root);
  teleop::TreadmillOptions tm_opt;
  if (auto t = root.optionalTable("treadmill")) tm_opt = teleop::TreadmillOptions::fromConfig(*t);
  teleop::VrOptions vr_opt;
  if (auto t = root.optionalTable("vr")) vr_opt = teleop::VrOptions::fromConfig(*t);
  std::optional<io::CurveKeys> keys;
  if (!options.key_file.empty()) keys = io::CurveKeys::load(options.key_file);
  std::optional<io::AuthorizedKeys> authorized;
  if (!options.authorized_keys.empty()) {
    if (!keys) throw std::invalid_argument("--authorized-keys needs --key-file (the robot's CURVE key pair)");
    authorized = io::AuthorizedKeys::load(options.authorized_keys);
  }
  // As the robot protocol's server (plant_server.cpp): an operator link that other hosts can reach
  // authenticates its operators, or the user says --insecure (and the summary says INSECURE).
  io::requireAuthenticatedUnlessLoopback(options.address, authorized.has_value(), options.insecure, "drive the robot");
  if (options.operator_clock != "wall" && options.operator_clock != "sim")
    throw std::invalid_argument("operator clock '" + options.operator_clock + "': expected \"wall\" or \"sim\"");
  const bool sim_clock = options.operator_clock == "sim";
  std::optional<SimClockOperator> sim_operator;
  if (sim_clock) sim_operator.emplace(scriptedOptions(root), vr_opt);

  cfg.overrideTiming(options.timing_override);
  cfg.overrideWholeBody(options.whole_body_override);
  cfg.overrideEngine(options.engine_override);
  const int max_cycles = static_cast<int>(std::ceil(options.duration_s / period));
  ControlSession session(cfg, options.connection, max_cycles);
  RobotRunSummary out;
  WalkSummary& summary = out.walk;
  summary = session.startSummary();
  summary.has_goal = false;
  control::WalkingController& controller = session.controller();
  io::RobotInterface& robot_if = session.robotInterface();
  io::RobotMeasurement& m = session.measurement();
  std::optional<LiveView> view;
  if (options.view_port >= 0) view.emplace(options.view_port, robot, summary.solver);
  model::RobotData truth(robot.model);
  const Eigen::Isometry3d X_WB0 = session.startBasePose();
  model::forwardKinematics(robot.model, truth, X_WB0, robot.home_posture);
  // The robot's head in the walking frame F at home: operator hand targets are head-relative (eq. 3).
  const Eigen::Isometry3d X_FW = controller.walkingFrame().inverse();
  const Eigen::Matrix3d R_F_head = (X_FW * model::framePose(robot.model, truth, robot.frames.head)).linear();
  const control::OperatorTargets home = controller.homeTargets();
  teleop::TreadmillApp treadmill(tm_opt);
  io::RobotCommandReceiver receiver(options.address, link_opt.limits, keys, authorized);
  // The robot's state back to the operator on the command port + 1, preallocated; publishing never blocks.
  std::unique_ptr<io::RobotStatePublisher> state_pub;
  try {
    state_pub = std::make_unique<io::RobotStatePublisher>(options.address, robot.model.nJoints(), keys, authorized);
  } catch (const std::invalid_argument& e) {
    summary.warnings.push_back(std::string("no robot state to the operator: ") + e.what());
  }
  io::RobotState state;
  state.joint_positions = robot.home_posture;
  const int state_every = std::max(1, static_cast<int>(std::lround(1.0 / (period * options.state_rate_hz))));
  auto publishState = [&](io::RobotSafety safety) {
    if (!state_pub) return;
    state.safety = safety;
    state.contact[0] = controller.telemetry().feet_contact[0];
    state.contact[1] = controller.telemetry().feet_contact[1];
    if (const auto& c = receiver.latest()) {
      state.session = c->session;
      state.sequence = c->sequence;
      state.command_timestamp_s = c->timestamp_s;
    }
    state.timestamp_s = io::systemClockSeconds();
    state.robot_time_s = m.time_s;
    state.X_WB = session.trueBasePose();
    state.received = static_cast<std::uint64_t>(receiver.stats().received);
    state.accepted = static_cast<std::uint64_t>(receiver.stats().accepted);
    state.dropped = static_cast<std::uint64_t>(receiver.stats().dropped_total());
    state.joint_positions = m.joint_positions;
    state_pub->publish(state);
  };

  RunRecorder rec(robot, max_cycles, !options.log.empty());
  rec.start(X_WB0, m.joint_positions);
  rec.setController(&controller);
  // The cycle's command: position references (velocity layer) or a torque command (torque layer).
  control::JointCommand command;
  command.resize(robot.model.nJoints());
  command.position = robot.home_posture;
  const Eigen::VectorXd& q_ref = command.position;
  std::vector<double> latencies;
  latencies.reserve(max_cycles);
  std::unique_ptr<QpStreamRecorder> qp_recorder;  // preallocated: the loop only copies
  if (!options.record_qp.empty()) qp_recorder = std::make_unique<QpStreamRecorder>(controller, max_cycles);
  bool link_up = false, stopped_for_link = false, seen_operator = false;
  double last_goal_t = -1e9;
  std::uint64_t last_used_sequence = 0, last_used_session = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  RobotLossGuard loss(options.connection, summary);
  bool follow_aligned = false;
  double user_yaw0 = 0, robot_yaw0 = 0, sq_heading = 0, sq_speed = 0;
  long n_speed = 0;
  std::vector<Eigen::Vector2d> base_xy(static_cast<std::size_t>(std::max(1.0, std::round(1.0 / period))),
                                       Eigen::Vector2d::Zero());  // the last second of base positions
  // The loop's real-time settings and the worker thread, as configured (undone with the session).
  session.startThreads(options.realtime, summary);
  for (int k = 0; k < max_cycles; ++k) {
    // Real time: the operator is a person on a treadmill, not a simulation.
    // In process the plant integrates at once, so the loop sleeps; a remote robot paces read().
    // An operator on simulated time needs no pacing: both sides follow the plant's clock.
    if (!options.connection.remote() && !sim_clock)
      std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(static_cast<double>(k) * period));
    if (!session.read()) {
      if (loss.lost()) break;  // the robot is silent: hold, and give up after give_up_s
      continue;
    }
    loss.back();
    const double t = m.time_s;
    // The link's clock: the system clock, or the simulated one with the in-process operator.
    const double now = sim_clock ? t : io::systemClockSeconds();
    if (sim_operator) sim_operator->deliver(now, receiver);
    else receiver.poll(now);
    const auto& cmd = receiver.latest();
    const bool fresh = cmd && now - receiver.latestArrival() <= link_opt.timeout_s;
    const Eigen::Isometry3d X_WM = controller.midFeetFrame(t);
    control::OperatorTargets targets = home;
    // The operator page's e-stop button (POST /estop on the view server) latches the same stop as the
    // link's emergency-stop message.
    const bool view_estop = view && view->estopRequested();
    if (receiver.emergencyStop() || view_estop) {
      if (!out.emergency_stopped) {
        controller.setCommand(trajectory::PlannerCommand::stop(), t);
        out.emergency_stop_source = receiver.emergencyStop() ? "link" : "view";
      }
      out.emergency_stopped = true;
    } else if (fresh) {
      rec.setOperatorCommand(cmd->user_speed_mps, cmd->user_yaw_rad);
      if (view) view->setOperatorCommand(cmd->user_speed_mps, cmd->user_yaw_rad);
      seen_operator = true;
      link_up = true;
      stopped_for_link = false;
      {
        // Following: heading and speed of the robot against the operator's, from the alignment on.
        const Eigen::Isometry3d X_true = session.trueBasePose();
        const double robot_yaw = yawOf(X_true.linear());
        if (!follow_aligned) {
          follow_aligned = true;
          user_yaw0 = cmd->user_yaw_rad;
          robot_yaw0 = robot_yaw;
        }
        const double err = wrapAngle(wrapAngle(cmd->user_yaw_rad - user_yaw0) - wrapAngle(robot_yaw - robot_yaw0)) * 180.0 / M_PI;
        sq_heading += err * err;
        out.heading_error_final_deg = err;
        out.heading_error_max_deg = std::max(out.heading_error_max_deg, std::abs(err));
        const std::size_t slot = static_cast<std::size_t>(k) % base_xy.size();
        const Eigen::Vector2d xy = X_true.translation().head<2>();
        if (k >= static_cast<int>(base_xy.size())) {
          const double v_robot = (xy - base_xy[slot]).norm() / (static_cast<double>(base_xy.size()) * period);
          const double v_op = std::min(cmd->user_speed_mps < tm_opt.speed_deadzone_mps ? 0.0 : cmd->user_speed_mps,
                                       tm_opt.max_robot_speed_mps);
          sq_speed += (v_op - v_robot) * (v_op - v_robot);
          ++n_speed;
        }
        base_xy[slot] = xy;
        ++out.following_samples;
      }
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
    if (!fresh) {
      rec.setOperatorCommand(std::nan(""), std::nan(""));
      if (view) view->setOperatorCommand(std::nan(""), std::nan(""));
    }
    controller.setOperatorTargets(targets);
    controller.step(m, command);
    if (view) {
      const io::RobotSafety safety = out.emergency_stopped ? io::RobotSafety::EmergencyStop
                                     : stopped_for_link    ? io::RobotSafety::LinkTimeout
                                                           : io::RobotSafety::Ok;
      const io::LinkStats& ls = receiver.stats();
      view->setLink(static_cast<int>(safety), fresh ? cmd->sequence : 0, fresh ? cmd->timestamp_s : 0.0, ls.received,
                    ls.accepted, ls.dropped_total());
    }
    if (view) view->publish(controller, session.trueBasePose(), m.joint_positions, t);
    if (qp_recorder) qp_recorder->record(t);
    command.sendTo(robot_if);
    if (fresh && (cmd->sequence != last_used_sequence || cmd->session != last_used_session)) {
      latencies.push_back(1e3 * ((sim_clock ? now : io::systemClockSeconds()) - cmd->timestamp_s));
      last_used_sequence = cmd->sequence;
      last_used_session = cmd->session;
    }
    rec.setWalkingFrame(controller.walkingFrame());
    rec.sample(controller.telemetry(), m, q_ref, session.trueBasePose(), true);
    if (k % state_every == 0)
      publishState(out.emergency_stopped ? io::RobotSafety::EmergencyStop
                   : stopped_for_link     ? io::RobotSafety::LinkTimeout
                                          : io::RobotSafety::Ok);
    robot_if.waitForNextCycle();
    ++summary.cycles;
    if (session.fallen(&summary.fall_time_s, &summary.fall_reason)) {
      summary.fell = true;
      break;
    }
    const bool idle = (seen_operator && !fresh) || out.emergency_stopped;
    if (idle && controller.isStanding(t) && now - receiver.latestArrival() > options.idle_exit_s) {
      summary.scenario_completed = true;
      break;
    }
  }
  // The final state a few times (PUB/SUB may drop one), so that the operator's summary has the end.
  for (int i = 0; i < 3 && state_pub; ++i) {
    publishState(summary.fell ? io::RobotSafety::Fallen
                 : out.emergency_stopped ? io::RobotSafety::EmergencyStop
                 : stopped_for_link ? io::RobotSafety::LinkTimeout
                                    : io::RobotSafety::Ok);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (state_pub) out.states_published = state_pub->published();
  session.stopWorker(summary);
  summary.simulated_s = session.simulatedSeconds();
  summary.real_time_factor = session.realTimeFactor();
  rec.finish(summary);
  reportRobotLink(session, summary);
  reportTiming(session, summary);
  if (session.plant()) {  // ground truth, as the scripted walk reports it (issue 28: it printed 0 here)
    const sim::FootSlip& slip = session.plant()->footSlip();
    summary.foot_slip_path_m = slip.path_m[0] + slip.path_m[1];
    summary.foot_slip_net_m = (slip.net_W[0] + slip.net_W[1]).norm();
  }
  if (!options.log.empty()) rec.writeLog(options.log, summary, options.config);
  if (qp_recorder) {
    summary.qp_recorded = qp_recorder->recorded();
    summary.qp_record_dropped = qp_recorder->dropped();
    qp_recorder->write(options.record_qp.string(), summary.solver);
  }
  out.latency_ms = percentiles(latencies);
  if (out.following_samples > 0) out.heading_error_rms_deg = std::sqrt(sq_heading / static_cast<double>(out.following_samples));
  if (n_speed > 0) out.speed_error_rms_mps = std::sqrt(sq_speed / static_cast<double>(n_speed));
  out.link = receiver.stats();
  out.link_security = io::linkSecurityDescription(options.address, keys.has_value(),
                                                  authorized ? authorized->keys.size() : 0, "operator");
  out.rejected_yaw_jumps = treadmill.rejectedJumps();
  if (view) {
    const io::ViewPageReport r = view->pageReport();
    out.page_reports = r.reports;
    if (r.reports > 0) {
      out.page_latency_p50_ms = r.latency_p50_ms;
      out.page_latency_p99_ms = r.latency_p99_ms;
      out.page_latency_samples = r.latency_samples;
      out.page_eye_fps = r.eye_fps;
    }
  }
  return out;
}

void writeRobotSummaryJson(const RobotRunSummary& s, io::JsonWriter& w) {
  w.beginObject();
  w.field("telewalk_version", telewalkVersion());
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
  w.field("security", s.link_security);
  w.field("refused_handshakes", s.link.refused_handshakes);
  w.field("refused_keys", s.link.refused_keys);
  w.endObject();
  writePercentilesJson(w, "latency_ms", s.latency_ms);
  w.field("states_published", s.states_published);
  w.field("link_timeouts", s.link_timeouts);
  w.field("emergency_stopped", s.emergency_stopped);
  w.field("emergency_stop_source", s.emergency_stop_source);
  w.key("operator_page");
  w.beginObject();
  w.field("reports", s.page_reports);
  w.field("head_to_frame_p50_ms", s.page_latency_p50_ms);
  w.field("head_to_frame_p99_ms", s.page_latency_p99_ms);
  w.field("head_to_frame_samples", s.page_latency_samples);
  w.field("eye_fps", s.page_eye_fps);
  w.endObject();
  w.field("rejected_yaw_jumps", s.rejected_yaw_jumps);
  w.key("following");
  w.beginObject();
  w.field("samples", s.following_samples);
  w.field("heading_error_rms_deg", s.heading_error_rms_deg);
  w.field("heading_error_final_deg", s.heading_error_final_deg);
  w.field("heading_error_max_deg", s.heading_error_max_deg);
  w.field("speed_error_rms_mps", s.speed_error_rms_mps);
  w.endObject();
  w.endObject();
}

}  // namespace telewalk::runtime
