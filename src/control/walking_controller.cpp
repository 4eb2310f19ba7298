#include "control/walking_controller.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "io/config.hpp"
#include "model/stance.hpp"

namespace telewalk::control {

namespace {

Eigen::Isometry3d toIsometry(const trajectory::FootState& f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(f.pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() << f.pose.x, f.pose.y, f.z;
  return X;
}

// The pose of an optional frame (-1: the robot has none; its task is off), else the base pose.
Eigen::Isometry3d optionalFramePose(const model::RobotModel& model, const model::RobotData& data, int frame) {
  return model::framePose(model, data, frame >= 0 ? frame : 0);
}

trajectory::PlanarPose toPlanar(const Eigen::Isometry3d& X) {
  return {X.translation().x(), X.translation().y(), std::atan2(X.linear()(1, 0), X.linear()(0, 0))};
}

}  // namespace

const char* toString(WholeBodyMode mode) { return mode == WholeBodyMode::Torque ? "torque" : "velocity"; }

trajectory::RobotWalkingGeometry walkingGeometry(const model::RobotDescription& robot) {
  const auto rect = [](const model::SoleRectangle& r) { return trajectory::SoleRect{r.x_min, r.x_max, r.y_min, r.y_max}; };
  trajectory::RobotWalkingGeometry g;
  g.com_height_m = robot.derived.com_height_m;
  g.sole = {rect(robot.contact.sole[0]), rect(robot.contact.sole[1])};
  g.has_zmp_box = robot.contact.zmp_box_declared;
  if (g.has_zmp_box) g.zmp_box = {rect(robot.contact.zmp_box[0]), rect(robot.contact.zmp_box[1])};
  g.zmp_offset = robot.contact.zmp_offset;
  const model::RobotGait& gait = robot.derived.gait;
  g.gait = {gait.step_width_m, gait.min_step_width_m, gait.max_step_length_m, gait.max_turn_per_step_deg, gait.source};
  return g;
}

WalkingControllerOptions WalkingControllerOptions::fromConfig(const io::ConfigTable& root,
                                                              const model::RobotDescription& robot) {
  WalkingControllerOptions o;
  const trajectory::RobotWalkingGeometry geometry = walkingGeometry(robot);
  o.layers = loadWalkingLayers(root, &geometry);
  if (auto t = root.optionalTable("whole_body")) {
    t->rejectUnknownKeys({"mode"});
    const std::string mode = t->getString("mode", "velocity");
    if (mode == "torque") o.whole_body_mode = WholeBodyMode::Torque;
    else if (mode != "velocity") t->fail("mode", fmt::format("'{}': expected \"velocity\" or \"torque\"", mode));
  }
  if (auto t = root.optionalTable("whole_body_qp")) o.whole_body = WholeBodyQpParams::fromConfig(*t);
  if (auto t = root.optionalTable("whole_body_torque")) {
    o.whole_body_torque = TorqueQpParams::fromConfig(*t);
    // A PD acceleration law sampled at period dt rings, then diverges, as kd dt and kp dt^2 approach
    // 2 and 4 (the explicit update's limits): refuse kd dt >= 1 and kp dt^2 >= 0.25, half and a sixteenth
    // of those, as gains whose time scale is too close to the period.
    const double dt = o.layers.trajectory.control_period_s;
    const TorqueQpParams& q = o.whole_body_torque;
    const std::pair<const char*, const char*> pairs[] = {{"com_kp", "com_kd"}, {"foot_kp", "foot_kd"},
                                                         {"hand_kp", "hand_kd"}, {"torso_kp", "torso_kd"},
                                                         {"neck_kp", "neck_kd"}, {"posture_kp", "posture_kd"}};
    const double values[][2] = {{q.com_kp, q.com_kd}, {q.foot_kp, q.foot_kd}, {q.hand_kp, q.hand_kd},
                                {q.torso_kp, q.torso_kd}, {q.neck_kp, q.neck_kd}, {q.posture_kp, q.posture_kd}};
    for (int k = 0; k < 6; ++k) {
      if (values[k][1] * dt >= 1.0)
        t->fail(pairs[k].second, fmt::format("{:g} 1/s is faster than the control period {:g} s allows (kd dt < 1)",
                                             values[k][1], dt));
      if (values[k][0] * dt * dt >= 0.25)
        t->fail(pairs[k].first, fmt::format("{:g} 1/s^2 is too stiff for the control period {:g} s (kp dt^2 < 0.25)",
                                            values[k][0], dt));
    }
    if (q.contact_kd * dt >= 1.0)
      t->fail("contact_kd", fmt::format("{:g} 1/s: contact_kd dt must stay below 1 at the period {:g} s", q.contact_kd, dt));
  }
  if (auto t = root.optionalTable("walking_controller")) {
    t->rejectUnknownKeys({"contact_force_threshold_n", "frame_yaw_time_constant_s", "base_estimator", "contact_detector",
                          "foot_stabilizer"});
    if (auto e = t->optionalTable("base_estimator")) o.base_estimator = estimation::BaseEstimatorOptions::fromConfig(*e);
    if (auto c = t->optionalTable("contact_detector"))
      o.contact_detector = estimation::ContactDetectorOptions::fromConfig(*c);
    o.contact_force_threshold_n =
        t->getDouble("contact_force_threshold_n", o.contact_force_threshold_n, io::Range::positive());
    o.frame_yaw_time_constant_s =
        t->getDouble("frame_yaw_time_constant_s", o.frame_yaw_time_constant_s, io::Range{0, 10});
    o.foot_stabilizer.min_force_n = o.contact_force_threshold_n;
    if (auto f = t->optionalTable("foot_stabilizer")) {
      const double min_force_n = o.foot_stabilizer.min_force_n;
      o.foot_stabilizer = FootStabilizerOptions::fromConfig(*f);
      if (!f->has("min_force_n")) o.foot_stabilizer.min_force_n = min_force_n;
    }
  }
  return o;
}

WalkingController::WalkingController(const model::RobotDescription& robot, const WalkingControllerOptions& options,
                                     std::unique_ptr<qp::QpSolver> solver)
    : robot_(robot), options_(options), trajectory_(options.layers.trajectory),
      smc_(options.layers.control, options.layers.trajectory),
      contacts_(options.contact_detector, robot.model.totalMass() * model::RobotDerived::kGravity),
      estimator_(robot, options.base_estimator),
      stabilizer_(options.foot_stabilizer, options.layers.trajectory.feet.zmp_box,
                  robot.model.totalMass() * model::RobotDerived::kGravity),
      measured_(robot.model), ik_(robot.model),
      dt_(options.layers.trajectory.control_period_s) {
  soles_[0] = robot.frames.left_sole;
  soles_[1] = robot.frames.right_sole;
  nu_ctrl_ = Eigen::VectorXd::Zero(robot.model.nv());
  const int n = robot.model.nJoints(), nv = robot.model.nv();
  s_ik_ = robot.home_posture;
  q_safe_ = robot.home_posture;
  J_com_.resize(3, nv);
  ref_.posture = robot.home_posture;
  s_lower_ = robot.model.lowerLimits();
  s_upper_ = robot.model.upperLimits();
  // The solver serves the layer of the mode; the other layer does not exist.
  if (options.whole_body_mode == WholeBodyMode::Torque)
    tqp_ = std::make_unique<TorqueWholeBodyQp>(robot, options.whole_body_torque, std::move(solver));
  else
    wbqp_ = std::make_unique<WholeBodyQp>(robot, options.whole_body, std::move(solver));
  last_torque_.resize(n);
}

Eigen::Isometry3d WalkingController::midFeetFrame(double t_s) const {
  trajectory::WalkingReference r;
  trajectory_.evaluate(t_s, r);
  const trajectory::PlanarPose m = trajectory::midFeetFrame(r.left.pose, r.right.pose);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() << m.x, m.y, 0.0;
  return X;
}

void WalkingController::reset(const io::RobotMeasurement& m) {
  const auto& model = robot_.model;
  s_ik_ = m.joint_positions;
  q_safe_ = s_ik_;
  X_WB_ik_ = model::basePoseFromFrame(model, ik_, s_ik_, robot_.frames.left_sole, Eigen::Isometry3d::Identity());
  contacts_.reset(true, true);
  stabilizer_.reset();
  estimator_.reset(m.joint_positions, 0, Eigen::Isometry3d::Identity());
  shift_p_.setZero();
  shift_yaw_ = 0;
  Eigen::Isometry3d X_WR = model::framePose(model, ik_, robot_.frames.right_sole);
  X_WR.linear() = model::yawOnly(X_WR.linear());
  X_WR.translation().z() = 0;
  trajectory_.reset({0, 0, 0}, toPlanar(X_WR), m.time_s);
  const Eigen::Vector3d com = model::centerOfMass(ik_);
  SimplifiedModelMeasurement sm;
  sm.com_W = com.head<2>();
  sm.zmp_W = com.head<2>();
  smc_.reset(sm);
  if (wbqp_) wbqp_->reset();
  if (tqp_) tqp_->reset(true, true);
  // Torque mode: until the first solve, hold the measured posture with the layer's joint impedance
  // and no feed-forward.
  last_torque_.feedforward_torque.setZero();
  last_torque_.position = m.joint_positions;
  last_torque_.velocity.setZero();
  if (tqp_) {
    last_torque_.stiffness = tqp_->jointStiffness();
    last_torque_.damping = tqp_->jointDamping();
  }
  // The operator's zero: the home hands, torso and head in the walking frame F.
  const Eigen::Isometry3d X_WM = midFeetFrame(m.time_s);
  frame_yaw_ = std::atan2(X_WM.linear()(1, 0), X_WM.linear()(0, 0));
  X_WF_ = X_WM;
  trajectory_.evaluate(m.time_s, plan_ref_);
  X_WF_.translation() << plan_ref_.dcm.com.x(), plan_ref_.dcm.com.y(), 0.0;
  const Eigen::Isometry3d X_FW = X_WF_.inverse();
  home_targets_.X_F_left_hand = X_FW * optionalFramePose(model, ik_, robot_.frames.left_hand);
  home_targets_.X_F_right_hand = X_FW * optionalFramePose(model, ik_, robot_.frames.right_hand);
  home_targets_.R_neck.setIdentity();
  targets_ = home_targets_;
  R_F_torso_home_ = X_FW.linear() * optionalFramePose(model, ik_, robot_.frames.torso).linear();
  R_F_head_home_ = X_FW.linear() * optionalFramePose(model, ik_, robot_.frames.head).linear();
  failures_ = 0;
}

void WalkingController::setCommand(const trajectory::PlannerCommand& command, double t_s) {
  if (!on_worker_) {
    trajectory_.setCommand(command, t_s);
    return;
  }
  queued_command_ = command;
  has_queued_command_ = true;
  pollPlanner(t_s);
}

void WalkingController::runOnWorker(std::atomic<std::uint32_t>* doorbell, double planning_lead_s) {
  doorbell_ = doorbell;
  // At least two periods: the worker gets a whole cycle, and the request is made before step().
  planning_lead_s_ = std::max(planning_lead_s, 2 * dt_);
  lead_s_ = planning_lead_s_;
  if (DcmMpc* mpc = smc_.mpc()) mpc->runOnWorker(doorbell);
  worker_stats_ = {};
  worker_stats_.on_worker = true;
  on_worker_ = true;
}

void WalkingController::ringDoorbell() {
  if (!doorbell_) return;
  doorbell_->fetch_add(1, std::memory_order_release);
  doorbell_->notify_one();
}

void WalkingController::pollPlanner(double t_s) {
  if (plan_job_.load(std::memory_order_acquire) == kPlanDone) {
    worker_stats_.plan_compute_max_s = std::max(worker_stats_.plan_compute_max_s, plan_compute_s_);
    if (trajectory_.installPlan(plan_request_, t_s)) {
      ++worker_stats_.plans_installed;
      lead_s_ = planning_lead_s_;
    } else {
      // Its merge point passed, or another plan took over meanwhile: ask again from the plan in
      // effect, unless a newer command is already waiting, with twice the lead if it came too late
      // (a loaded worker), up to kMaxPlanningLead_s.
      ++worker_stats_.plans_stale;
      if (plan_request_.start.t_start_s < t_s) lead_s_ = std::min(2 * lead_s_, std::max(kMaxPlanningLead_s, planning_lead_s_));
      if (!has_queued_command_) {
        queued_command_ = plan_request_.command;
        has_queued_command_ = true;
      }
    }
    plan_job_.store(kPlanIdle, std::memory_order_relaxed);
  }
  if (has_queued_command_ && plan_job_.load(std::memory_order_relaxed) == kPlanIdle) {
    plan_request_ = trajectory_.prepareRequest(queued_command_, t_s, lead_s_);
    has_queued_command_ = false;
    ++worker_stats_.plan_requests;
    plan_job_.store(kPlanRequested, std::memory_order_release);
    ringDoorbell();
  }
}

bool WalkingController::serveWorker() {
  bool worked = false;
  if (plan_job_.load(std::memory_order_acquire) == kPlanRequested) {
    const auto t0 = std::chrono::steady_clock::now();
    trajectory_.computePlan(plan_request_);
    plan_compute_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    plan_job_.store(kPlanDone, std::memory_order_release);
    worked = true;
  }
  if (DcmMpc* mpc = smc_.mpc()) worked = mpc->serveWorker() || worked;
  return worked;
}

WorkerStats WalkingController::workerStats() const {
  WorkerStats s = worker_stats_;
  if (const DcmMpc* mpc = smc_.mpc()) s.mpc = mpc->workerStats();
  return s;
}

bool WalkingController::prepare(const io::RobotMeasurement& m) {
  cycle_start_ = std::chrono::steady_clock::now();
  const auto& model = robot_.model;
  const double t = m.time_s;
  cycle_t_s_ = t;
  // A measurement with NaN/Inf (a broken sensor or a garbled message) is never acted on.
  if (!std::isfinite(t) || !m.joint_positions.allFinite() || !m.joint_velocities.allFinite() ||
      !m.left_foot_wrench.allFinite() || !m.right_foot_wrench.allFinite()) {
    ++failures_;
    ++rejected_measurements_;
    telemetry_.held_reference = true;
    return false;
  }
  if (on_worker_) pollPlanner(t);
  trajectory_.advance(t);
  trajectory_.evaluate(t, plan_ref_);
  // Contacts from the foot forces; the base from the IMU and the leg kinematics (or the plan, for
  // comparison: base_estimator.source = "plan").
  contacts_.update(m.left_foot_wrench[2], m.right_foot_wrench[2]);
  const bool plan_source = options_.base_estimator.source == estimation::BaseEstimatorOptions::Source::Plan;
  const bool contact[2] = {plan_source ? plan_ref_.left.in_contact : contacts_.inContact(0),
                           plan_source ? plan_ref_.right.in_contact : contacts_.inContact(1)};
  const Eigen::Isometry3d plan_soles[2] = {toIsometry(plan_ref_.left), toIsometry(plan_ref_.right)};
  estimator_.update(m, contact, plan_soles, dt_);
  // The controller regulates the robot against the plan, whose feet are where the plan put them: it
  // sees the estimate moved so that the stance sole's position and heading are the planned ones.
  // Roll and pitch (foot roll, a tilted body) stay the estimator's; the world estimate itself (and its
  // drift) is the estimator's (telemetry base_estimated).
  const int stance = estimator_.stance();
  const Eigen::Isometry3d X_W_sole_est = model::framePose(model, estimator_.data(), soles_[stance]);
  const double yaw_shift = trajectory::wrapAngle(std::atan2(plan_soles[stance].linear()(1, 0), plan_soles[stance].linear()(0, 0)) -
                                                 std::atan2(X_W_sole_est.linear()(1, 0), X_W_sole_est.linear()(0, 0)));
  // First-order filtered: a foot landing off its planned place moves the controller's view smoothly.
  const double a = std::min(1.0, dt_ / kShiftTimeConstant_s);
  shift_yaw_ += a * (yaw_shift - shift_yaw_);
  Eigen::Isometry3d X_shift = Eigen::Isometry3d::Identity();
  X_shift.linear() = Eigen::AngleAxisd(shift_yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_shift = plan_soles[stance].translation() - X_shift.linear() * X_W_sole_est.translation();
  shift_p_ += a * (p_shift - shift_p_);
  X_shift.translation() = shift_p_;
  if (plan_source) X_shift.setIdentity();
  model::forwardKinematics(model, measured_, X_shift * estimator_.basePose(), m.joint_positions);
  nu_ctrl_ = estimator_.velocity();
  nu_ctrl_.head<3>() = X_shift.linear() * estimator_.velocity().head<3>();
  nu_ctrl_.segment<3>(3) = X_shift.linear() * estimator_.velocity().segment<3>(3);
  const model::RobotData& measured = measured_;

  // Measured CoM, CoM velocity and ZMP (from the foot wrenches, weighted by vertical force).
  const Eigen::Vector3d com = model::centerOfMass(measured);
  model::comJacobian(model, measured, J_com_);
  Eigen::Vector3d com_vel;
  com_vel.noalias() = J_com_ * nu_ctrl_;
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();
  double fz_total = 0;
  const io::Wrench* w[2] = {&m.left_foot_wrench, &m.right_foot_wrench};
  const int* soles = soles_;
  for (int f = 0; f < 2; ++f) {
    telemetry_.feet_measured[f] = model::framePose(model, measured, soles[f]);
    const double fz = (*w[f])[2];
    if (fz < options_.contact_force_threshold_n) continue;
    const Eigen::Vector3d p_S(-(*w[f])[4] / fz, (*w[f])[3] / fz, 0.0);
    zmp += fz * (telemetry_.feet_measured[f] * p_S).head<2>();
    fz_total += fz;
  }
  zmp = fz_total > 0 ? Eigen::Vector2d(zmp / fz_total) : com.head<2>();
  SimplifiedModelMeasurement sm;
  sm.com_W = com.head<2>();
  sm.com_velocity_W = com_vel.head<2>();
  sm.zmp_W = zmp;
  const WholeBodyReference& wb = smc_.update(t, trajectory_, sm);
  wb_ = &wb;
  com_ = com;
  zmp_ = zmp;

  // Foot-level stabilisation: the planned soles corrected from the foot sensors.
  const SoleReference* planned[2] = {&wb.left, &wb.right};
  for (int f = 0; f < 2; ++f) {
    stabilizer_in_.wrench[f] = w[f];
    stabilizer_in_.planned[f] = {planned[f]->X_WSole, planned[f]->V_WSole, planned[f]->in_contact};
    stabilizer_in_.sensed_contact[f] = contacts_.inContact(f);
  }
  stabilizer_in_.zmp_desired_W = wb.zmp_W;
  stabilizer_.update(stabilizer_in_, dt_, stabilized_);

  // Whole-body references in W.
  ref_.com_position = wb.com_position_W;
  ref_.com_velocity = wb.com_velocity_W;
  ref_.left_foot = stabilized_[0].X_WSole;
  ref_.right_foot = stabilized_[1].X_WSole;
  ref_.left_foot_velocity = stabilized_[0].V_WSole;
  ref_.right_foot_velocity = stabilized_[1].V_WSole;
  // The walking frame F: under the planned CoM, yaw filtered from the mid-feet yaw.
  const trajectory::PlanarPose mid = trajectory::midFeetFrame(plan_ref_.left.pose, plan_ref_.right.pose);
  const double tau = options_.frame_yaw_time_constant_s;
  frame_yaw_ += (tau > 0 ? std::min(1.0, dt_ / tau) : 1.0) * trajectory::wrapAngle(mid.yaw - frame_yaw_);
  frame_yaw_ = trajectory::wrapAngle(frame_yaw_);
  X_WF_.linear() = Eigen::AngleAxisd(frame_yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WF_.translation() << plan_ref_.dcm.com.x(), plan_ref_.dcm.com.y(), 0.0;
  ref_.left_hand = X_WF_ * targets_.X_F_left_hand;
  ref_.right_hand = X_WF_ * targets_.X_F_right_hand;
  // Feed-forward: F translates with the planned CoM velocity; the yaw rate of F is left to feedback.
  const Eigen::Vector3d v_F(plan_ref_.dcm.com_velocity.x(), plan_ref_.dcm.com_velocity.y(), 0.0);
  const Vector6d* v_hand[2] = {&targets_.V_F_left_hand, &targets_.V_F_right_hand};
  Vector6d* v_ref[2] = {&ref_.left_hand_velocity, &ref_.right_hand_velocity};
  for (int h = 0; h < 2; ++h) {
    v_ref[h]->head<3>() = v_F + X_WF_.linear() * v_hand[h]->head<3>();
    v_ref[h]->tail<3>() = X_WF_.linear() * v_hand[h]->tail<3>();
  }
  ref_.torso_orientation = X_WF_.linear() * R_F_torso_home_;
  ref_.head_orientation = X_WF_.linear() * R_F_head_home_ * targets_.R_neck;
  ref_.walking = !trajectory_.isStanding(t);

  ref_.zmp = wb.zmp_W;
  // The torque layer's contacts: the plan's, and a swing foot that touched down early during its
  // descent (the stabilizer saw it): held there, it would bounce on the ground at the control rate
  // (measured at 1 kHz: 300 Hz chatter, 1316 sensor contact switches in walk.toml against 78 planned).
  ref_.left_contact = wb.left.in_contact || stabilizer_.foot(0).early_touchdown;
  ref_.right_contact = wb.right.in_contact || stabilizer_.foot(1).early_touchdown;
  return true;
}

bool WalkingController::step(const io::RobotMeasurement& m, Eigen::Ref<Eigen::VectorXd> q_ref) {
  if (tqp_ || !prepare(m)) {
    q_ref = q_safe_;  // torque mode: the last measured posture
    return false;
  }
  const auto& model = robot_.model;
  model::forwardKinematics(model, ik_, X_WB_ik_, s_ik_);
  const qp::QpResult& r = wbqp_->solve(ik_, s_ik_, ref_, dt_);
  const bool ok = r.isSolutionUsable();
  if (ok) {
    model::integrateConfiguration(X_WB_ik_, s_ik_, wbqp_->velocity(), dt_);
    s_ik_ = s_ik_.cwiseMax(s_lower_).cwiseMin(s_upper_);
    q_safe_ = s_ik_;
  } else {
    ++failures_;
  }
  q_ref = q_safe_;

  telemetry_.qp_active_inequalities = std::max(0, r.summary.active_constraints - wbqp_->numEqualities());
  fillTelemetry(r, ok);
  return ok;
}

bool WalkingController::step(const io::RobotMeasurement& m, JointCommand& command) {
  if (!tqp_) {
    command.is_torque = false;
    return step(m, command.position);
  }
  command.is_torque = true;
  if (!prepare(m)) {
    command.torque = last_torque_;  // same sizes: no allocation
    command.position = last_torque_.position;
    return false;
  }
  return stepTorque(m, command);
}

bool WalkingController::stepTorque(const io::RobotMeasurement& m, JointCommand& command) {
  // The torque layer works at the measured state (the estimate as the controller sees it, see
  // prepare()): it needs the velocities' kinematics too.
  model::forwardVelocities(robot_.model, measured_, nu_ctrl_);
  const qp::QpResult& r = tqp_->solve(measured_, m.joint_positions, nu_ctrl_, ref_, dt_);
  const bool ok = r.isSolutionUsable();
  if (ok) {
    // The joint impedance acts around where the QP's accelerations take the joints within one period,
    // so a held command (a late or lost cycle) holds the robot there.
    const int n = robot_.model.nJoints();
    const auto s_ddot = tqp_->accelerations().tail(n);
    last_torque_.feedforward_torque = tqp_->torques();
    last_torque_.velocity = m.joint_velocities + s_ddot * dt_;
    last_torque_.position = m.joint_positions + m.joint_velocities * dt_ + 0.5 * dt_ * dt_ * s_ddot;
    // stiffness and damping: the layer's constants, set in reset().
  } else {
    ++failures_;
  }
  command.torque = last_torque_;
  command.position = last_torque_.position;
  q_safe_ = m.joint_positions;
  telemetry_.qp_active_inequalities = tqp_->statistics().active_inequalities;
  telemetry_.torque_limit_ratio = tqp_->statistics().max_torque_ratio;
  telemetry_.friction_ratio = tqp_->statistics().max_friction_ratio;
  fillTelemetry(r, ok);
  return ok;
}

void WalkingController::fillTelemetry(const qp::QpResult& r, bool ok) {
  // What prepare() stored this cycle.
  const WholeBodyReference& wb = *wb_;
  const model::RobotData& measured = measured_;
  const Eigen::Vector3d& com = com_;
  const Eigen::Vector2d& zmp = zmp_;
  const auto& model = robot_.model;
  const double t = cycle_t_s_;
  telemetry_.t_s = t;
  telemetry_.com_measured = com;
  telemetry_.com_desired = wb.com_position_W;
  telemetry_.dcm_measured = wb.dcm_measured_W;
  telemetry_.dcm_desired = wb.dcm_reference_W;
  telemetry_.zmp_measured = zmp;
  telemetry_.zmp_desired = wb.zmp_W;
  // The plan's soles (the measured ones are aligned to the plan, see above); the stabilizer's
  // corrections are reported apart.
  telemetry_.feet_desired[0] = wb.left.X_WSole;
  telemetry_.feet_desired[1] = wb.right.X_WSole;
  for (int f = 0; f < 2; ++f) telemetry_.stabilizer[f] = stabilizer_.foot(f);
  telemetry_.stabilizer_alpha = stabilizer_.alpha();
  telemetry_.early_touchdowns = stabilizer_.earlyTouchdowns();
  telemetry_.late_touchdowns = stabilizer_.lateTouchdowns();
  telemetry_.feet_contact[0] = wb.left.in_contact;
  telemetry_.feet_contact[1] = wb.right.in_contact;
  telemetry_.hands_measured[0] = optionalFramePose(model, measured, robot_.frames.left_hand);
  telemetry_.hands_measured[1] = optionalFramePose(model, measured, robot_.frames.right_hand);
  telemetry_.sensor_contact[0] = contacts_.inContact(0);
  telemetry_.sensor_contact[1] = contacts_.inContact(1);
  telemetry_.sensor_contact_switches = contacts_.switches();
  telemetry_.stance_switches = estimator_.stanceSwitches();
  telemetry_.base_estimated = estimator_.basePose();
  telemetry_.hands_desired[0] = ref_.left_hand;
  telemetry_.hands_desired[1] = ref_.right_hand;
  telemetry_.qp_status = r.status;
  telemetry_.qp_solve_time_s = r.solve_time_s;
  telemetry_.qp_iterations = r.iterations;
  telemetry_.walking = ref_.walking;
  telemetry_.held_reference = !ok;
  telemetry_.cycle_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - cycle_start_).count();
}


}  // namespace telewalk::control
