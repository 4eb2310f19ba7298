#include "control/whole_body/torque_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/config.hpp"

namespace telewalk::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TorqueQpParams TorqueQpParams::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  t.rejectUnknownKeys({"com_kp", "com_kd", "foot_kp", "foot_kd", "contact_kd", "hand_kp", "hand_kd", "torso_kp",
                       "torso_kd", "neck_kp", "neck_kd", "posture_kp", "posture_kd", "com_weight", "torso_weight",
                       "neck_weight", "hand_weight", "posture_weight", "force_weight", "regularization",
                       "min_normal_force_n", "max_normal_force_ratio", "contact_ramp_s", "torque_limit_scale",
                       "velocity_limit_scale", "limit_margin_rad", "limit_horizon_s", "joint_stiffness_scale",
                       "joint_damping_s", "swing_foot_weight", "motor_compensation"});
  TorqueQpParams p;
  // Second-order gains: Kp [1/s^2], Kd [1/s]; a gain whose time scale is below one period is refused
  // where the period is known (the walking controller).
  const Range gain{0.0, 1e5, false, false};  // [0, 1e5]: 0 turns a term off
  const std::pair<const char*, double*> gains[] = {{"com_kp", &p.com_kp}, {"com_kd", &p.com_kd}, {"foot_kp", &p.foot_kp},
                        {"foot_kd", &p.foot_kd}, {"contact_kd", &p.contact_kd}, {"hand_kp", &p.hand_kp},
                        {"hand_kd", &p.hand_kd}, {"torso_kp", &p.torso_kp}, {"torso_kd", &p.torso_kd},
                        {"neck_kp", &p.neck_kp}, {"neck_kd", &p.neck_kd}, {"posture_kp", &p.posture_kp},
                        {"posture_kd", &p.posture_kd}};
  for (auto [key, v] : gains) *v = t.getDouble(key, *v, gain);
  const Range weight{0.0, 1e6, false, false};  // [0, 1e6]: 0 turns a task off
  p.com_weight = t.getDouble("com_weight", p.com_weight, Range{0.0, 1e6, true, false});
  p.torso_weight = t.getDouble("torso_weight", p.torso_weight, weight);
  p.neck_weight = t.getDouble("neck_weight", p.neck_weight, weight);
  if (t.has("hand_weight")) {
    const auto v = t.getDoubleArray("hand_weight", 6, Range::nonNegative());
    p.hand_weight = Eigen::Map<const Vector6d>(v.data());
  }
  p.posture_weight = t.getDouble("posture_weight", p.posture_weight, Range{0.0, 1e6, true, false});
  p.force_weight = t.getDouble("force_weight", p.force_weight, Range{1e-12, 1.0});
  p.regularization = t.getDouble("regularization", p.regularization, Range{1e-12, 1.0});
  p.min_normal_force_n = t.getDouble("min_normal_force_n", p.min_normal_force_n, Range{0.0, 1e3});
  p.max_normal_force_ratio = t.getDouble("max_normal_force_ratio", p.max_normal_force_ratio, Range{0.5, 20.0});
  p.contact_ramp_s = t.getDouble("contact_ramp_s", p.contact_ramp_s, Range{0.0, 1.0});
  p.torque_limit_scale = t.getDouble("torque_limit_scale", p.torque_limit_scale, Range{0.05, 1.0});
  p.velocity_limit_scale = t.getDouble("velocity_limit_scale", p.velocity_limit_scale, Range{0.01, 1.0});
  p.limit_margin_rad = t.getDouble("limit_margin_rad", p.limit_margin_rad, Range{0.0, 0.2});
  p.limit_horizon_s = t.getDouble("limit_horizon_s", p.limit_horizon_s, Range{0.0, 1.0});
  p.motor_compensation = t.getBool("motor_compensation", p.motor_compensation);
  p.swing_foot_weight = t.getDouble("swing_foot_weight", p.swing_foot_weight, Range{0.0, 1e6, true, false});
  p.joint_stiffness_scale = t.getDouble("joint_stiffness_scale", p.joint_stiffness_scale, Range{0.0, 10.0});
  p.joint_damping_s = t.getDouble("joint_damping_s", p.joint_damping_s, Range{0.0, 1.0});
  return p;
}

TorqueWholeBodyQp::TorqueWholeBodyQp(const model::RobotDescription& robot, const TorqueQpParams& params,
                                     std::unique_ptr<qp::QpSolver> solver)
    : model_(robot.model), frames_(robot.frames), params_(params), solver_(std::move(solver)),
      n_(robot.model.nJoints()), nv_(robot.model.nv()), nx_(robot.model.nv() + kForces),
      n_rows_(kEqualities + 2 * kCorners * kRowsPerCorner + robot.model.nJoints()), mu_(robot.contact.friction),
      weight_n_(robot.model.totalMass() * model::kStandardGravity), dyn_(robot.model) {
  if (!solver_) throw std::invalid_argument("TorqueWholeBodyQp: no solver");
  qp_.resize(nx_, n_rows_);
  solver_->reserve(nx_, n_rows_);
  M_.resize(nv_, nv_);
  J6_.resize(6, nv_);
  Jc_.resize(kForces, nv_);
  WJ_.resize(6, nv_);
  J_com_.resize(3, nv_);
  h_.resize(nv_);
  nu_dot_.setZero(nv_);
  f_.setZero(kForces);
  tau_.setZero(n_);
  Ax_.setZero(n_rows_);
  // Corners of each sole rectangle, counter-clockwise from back-right, in the sole frame.
  for (int foot = 0; foot < 2; ++foot) {
    const model::SoleRectangle& r = robot.contact.sole[foot];
    corner_S_[foot][0] = {r.x_min, r.y_min, r.z};
    corner_S_[foot][1] = {r.x_max, r.y_min, r.z};
    corner_S_[foot][2] = {r.x_max, r.y_max, r.z};
    corner_S_[foot][3] = {r.x_min, r.y_max, r.z};
  }
  tau_max_ = robot.effort_limits * params_.torque_limit_scale;
  s_lo_ = model_.lowerLimits().array() + params_.limit_margin_rad;
  s_hi_ = model_.upperLimits().array() - params_.limit_margin_rad;
  v_max_ = (robot.velocity_limits.size() == n_ ? robot.velocity_limits : model_.velocityLimits()) *
           params_.velocity_limit_scale;
  armature_.setZero(n_);
  viscous_.setZero(n_);
  coulomb_.setZero(n_);
  posture_weight_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    const int group = robot.joint_group.empty() ? -1 : robot.joint_group[j];
    if (group >= 0 && params_.motor_compensation) {
      armature_[j] = robot.groups[group].reflected_inertia_kgm2;
      viscous_[j] = robot.groups[group].friction_viscous_nms;
      coulomb_[j] = robot.groups[group].friction_coulomb_nm;
    }
  }
  for (int j = 0; j < n_; ++j) {
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[j];
    // A group's posture_weight is relative to the velocity layer's default of 1, so it scales here too.
    const double group_w = g >= 0 && robot.groups[g].posture_weight > 0 ? robot.groups[g].posture_weight : 1.0;
    posture_weight_[j] = params_.posture_weight * group_w;
  }
  // The command's joint impedance from the robot's scale: m g h_com [N m/rad] is the stiffness that
  // holds the whole robot leaning by one radian.
  const double k_robot = weight_n_ * robot.derived.com_height_m;
  kp_joint_.setConstant(n_, params_.joint_stiffness_scale * k_robot);
  kd_joint_ = kp_joint_ * params_.joint_damping_s;
  using model::JointRole;
  hands_on_ = frames_.left_hand >= 0 && frames_.right_hand >= 0 && robot.hasRole(JointRole::Arm);
  neck_on_ = frames_.head >= 0 && robot.hasRole(JointRole::Neck);
  torso_on_ = frames_.torso >= 0 && robot.hasRole(JointRole::Torso);
  reset();
}

void TorqueWholeBodyQp::reset(bool left_contact, bool right_contact) {
  rho_[0] = left_contact ? 1.0 : 0.0;
  rho_[1] = right_contact ? 1.0 : 0.0;
  have_previous_ = false;
  for (int k = 0; k < 2; ++k) {
    foot_accel_ff_[k].setZero();
    hand_accel_ff_[k].setZero();
  }
  solver_->resetWarmStart();
}

void TorqueWholeBodyQp::addTask(const Eigen::Ref<const Eigen::MatrixXd>& J,
                                const Eigen::Ref<const Eigen::VectorXd>& a_minus_bias,
                                const Eigen::Ref<const Eigen::VectorXd>& weight) {
  const Eigen::Index r = J.rows();
  WJ_.topRows(r).noalias() = weight.asDiagonal() * J;
  qp_.H.topLeftCorner(nv_, nv_).noalias() += J.transpose() * WJ_.topRows(r);
  qp_.g.head(nv_).noalias() -= WJ_.topRows(r).transpose() * a_minus_bias;
}

const qp::QpResult& TorqueWholeBodyQp::solve(const model::RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                                             const Eigen::Ref<const Eigen::VectorXd>& nu,
                                             const WholeBodyQpReferences& ref, double dt_s) {
  const auto& P = params_;
  model::massMatrix(model_, data, dyn_, M_);
  model::biasForces(model_, data, dyn_, nu, model::kStandardGravity, h_);
  // The motors as the robot TOML describes them: reflected inertia on the joint diagonal, and the
  // friction the torques must overcome, smoothed near zero velocity as the plant's (measured without
  // these: the swing foot reached 40 % of its yaw rate in the 90 degree turn, the turn ended 35 deg short).
  M_.diagonal().tail(n_) += armature_;
  for (int j = 0; j < n_; ++j) {
    const double sd = nu[6 + j];
    h_[6 + j] += viscous_[j] * sd + coulomb_[j] * std::clamp(sd / kFrictionBand_radps, -1.0, 1.0);
  }

  // Contact ramps: a touchdown raises the bounds over contact_ramp_s; a lift-off drops them at once
  // (the plan's ZMP has left that foot during the double support before it).
  const bool contact[2] = {ref.left_contact, ref.right_contact};
  const double ramp_step = P.contact_ramp_s > 0 ? dt_s / P.contact_ramp_s : 1.0;
  for (int foot = 0; foot < 2; ++foot) rho_[foot] = contact[foot] ? std::min(1.0, rho_[foot] + ramp_step) : 0.0;

  // Feed-forward accelerations from the references' velocities (zero at the first solve).
  const Eigen::Isometry3d* foot_ref[2] = {&ref.left_foot, &ref.right_foot};
  const Vector6d* foot_vel[2] = {&ref.left_foot_velocity, &ref.right_foot_velocity};
  const Eigen::Isometry3d* hand_ref[2] = {&ref.left_hand, &ref.right_hand};
  const Vector6d* hand_vel[2] = {&ref.left_hand_velocity, &ref.right_hand_velocity};
  if (!have_previous_) {
    for (int k = 0; k < 2; ++k) {
      prev_foot_velocity_[k] = *foot_vel[k];
      prev_hand_velocity_[k] = *hand_vel[k];
    }
    have_previous_ = true;
  }
  // The feed-forward accelerations: the references' velocity differences, low-passed over
  // kFeedForwardFilter_s so that at 1 kHz the stabilizer's per-cycle corrections are not amplified a
  // thousand times (at 100 Hz the filter passes the difference unchanged).
  const double alpha = std::min(1.0, dt_s / kFeedForwardFilter_s);
  for (int k = 0; k < 2; ++k) {
    foot_accel_ff_[k] += alpha * ((*foot_vel[k] - prev_foot_velocity_[k]) / dt_s - foot_accel_ff_[k]);
    hand_accel_ff_[k] += alpha * ((*hand_vel[k] - prev_hand_velocity_[k]) / dt_s - hand_accel_ff_[k]);
  }

  qp_.H.setZero();
  qp_.g.setZero();
  qp_.A.setZero();
  qp_.H.diagonal().head(nv_).setConstant(P.regularization);
  qp_.H.diagonal().tail(kForces).setConstant(P.force_weight);

  // Corner Jacobians (linear, W): v_corner = v_F + omega_F x r = (J_lin - [r]x J_ang) nu.
  const int sole[2] = {frames_.left_sole, frames_.right_sole};
  Eigen::Matrix3d R_sole[2];
  for (int foot = 0; foot < 2; ++foot) {
    const Eigen::Isometry3d X = model::framePose(model_, data, sole[foot]);
    R_sole[foot] = X.linear();
    model::frameJacobian(model_, data, sole[foot], J6_);
    for (int k = 0; k < kCorners; ++k) {
      const Eigen::Vector3d r = X.linear() * corner_S_[foot][k];
      auto Jk = Jc_.middleRows<3>(3 * (foot * kCorners + k));
      Jk = J6_.topRows<3>();
      Jk.noalias() -= model::skew(r) * J6_.bottomRows<3>();
    }
    // The foot rows: stance keeps the sole still (its velocity damped), swing tracks the trajectory.
    const Vector6d v_F = J6_ * nu;
    const Vector6d bias = model::frameBiasAcceleration(model_, data, sole[foot]);
    Vector6d a_star;
    if (contact[foot]) {
      a_star = -P.contact_kd * v_F;
    } else {
      const Vector6d& a_ff = foot_accel_ff_[foot];
      a_star.head<3>() = a_ff.head<3>() + P.foot_kp * (foot_ref[foot]->translation() - X.translation()) +
                         P.foot_kd * (foot_vel[foot]->head<3>() - v_F.head<3>());
      a_star.tail<3>() = a_ff.tail<3>() - P.foot_kp * orientationError(X.linear(), foot_ref[foot]->linear()) +
                         P.foot_kd * (foot_vel[foot]->tail<3>() - v_F.tail<3>());
    }
    const int row = 6 + 6 * foot;
    qp_.A.block(row, 0, 6, nv_) = J6_;
    if (contact[foot]) {
      qp_.lbA.segment<6>(row) = a_star - bias;
      qp_.ubA.segment<6>(row) = a_star - bias;
    } else {
      // A swing foot is a task, weighed high but not hard: with the leg's six joints spent on a hard
      // foot row, the torque limits would have nothing left to give and the QP could be infeasible.
      // Its rows stay in place, free, so the problem keeps its size.
      qp_.lbA.segment<6>(row).setConstant(-kInf);
      qp_.ubA.segment<6>(row).setConstant(kInf);
      // Lvalues: a Ref<const VectorXd> bound to an expression would evaluate it on the heap.
      const Vector6d target = a_star - bias, weight = Vector6d::Constant(P.swing_foot_weight);
      addTask(J6_, target, weight);
    }
  }

  // Floating-base rows: M_b nu_dot - J_c,b' f = -h_b.
  qp_.A.topLeftCorner(6, nv_) = M_.topRows(6);
  qp_.A.block(0, nv_, 6, kForces) = -Jc_.leftCols<6>().transpose();
  qp_.lbA.head<6>() = -h_.head<6>();
  qp_.ubA.head<6>() = -h_.head<6>();

  // Contact rows and force bounds, per corner: the pyramid along the sole's axes and the normal force.
  const double f_max = P.max_normal_force_ratio * weight_n_;
  const double f_min_corner = P.min_normal_force_n / kCorners;
  for (int foot = 0; foot < 2; ++foot) {
    const Eigen::Vector3d t1 = R_sole[foot].col(0), t2 = R_sole[foot].col(1), nrm = R_sole[foot].col(2);
    for (int k = 0; k < kCorners; ++k) {
      const int var = nv_ + 3 * (foot * kCorners + k);
      const int row = kEqualities + kRowsPerCorner * (foot * kCorners + k);
      const bool loaded = rho_[foot] > 0;
      // An unloaded foot: its forces fixed at zero by their bounds, its rows free (rows that would be
      // equalities 0 = 0 would make the active constraints dependent).
      qp_.lb.segment<3>(var).setConstant(loaded ? -kInf : 0.0);
      qp_.ub.segment<3>(var).setConstant(loaded ? kInf : 0.0);
      // The pyramid inscribed in the friction cone (facets at mu / sqrt(2)): every force it allows is
      // inside the cone, |f_t| <= mu f_n (the circumscribed one would allow sqrt(2) mu f_n diagonally).
      const double m = mu_ / std::sqrt(2.0);
      const Eigen::Vector3d facet[4] = {t1 - m * nrm, -t1 - m * nrm, t2 - m * nrm, -t2 - m * nrm};
      for (int r = 0; r < 4; ++r) {
        qp_.A.block<1, 3>(row + r, var) = facet[r].transpose();
        qp_.lbA[row + r] = -kInf;
        qp_.ubA[row + r] = loaded ? 0.0 : kInf;
      }
      qp_.A.block<1, 3>(row + 4, var) = nrm.transpose();
      qp_.lbA[row + 4] = loaded ? rho_[foot] * f_min_corner : -kInf;
      qp_.ubA[row + 4] = loaded ? rho_[foot] * f_max : kInf;
    }
  }

  // Torque rows: -tau_max <= M_j nu_dot + h_j - J_c,j' f <= tau_max.
  const int torque_row = kEqualities + 2 * kCorners * kRowsPerCorner;
  qp_.A.block(torque_row, 0, n_, nv_) = M_.bottomRows(n_);
  qp_.A.block(torque_row, nv_, n_, kForces) = -Jc_.rightCols(n_).transpose();
  qp_.lbA.segment(torque_row, n_) = -tau_max_ - h_.tail(n_);
  qp_.ubA.segment(torque_row, n_) = tau_max_ - h_.tail(n_);

  // Joint accelerations that keep, over the horizon T = max(dt, limit_horizon_s), the velocity within
  // its limit and the position within its range (s + s_dot T + s_ddot T^2 / 2). Over one period at
  // 1 kHz the same bounds would ask a joint near its limit to stop within a millisecond, beyond any
  // torque limit (measured: infeasible QPs in single support). Outside the range: back at the bound.
  qp_.lb.head<6>().setConstant(-kInf);
  qp_.ub.head<6>().setConstant(kInf);
  const double T = std::max(dt_s, P.limit_horizon_s), T2 = T * T;
  for (int j = 0; j < n_; ++j) {
    const double sd = nu[6 + j];
    double lo = (-v_max_[j] - sd) / T, hi = (v_max_[j] - sd) / T;
    lo = std::max(lo, 2 * (s_lo_[j] - s[j] - sd * T) / T2);
    hi = std::min(hi, 2 * (s_hi_[j] - s[j] - sd * T) / T2);
    if (lo > hi) (s[j] > s_hi_[j] ? lo : hi) = (s[j] > s_hi_[j] ? hi : lo);
    qp_.lb[6 + j] = lo;
    qp_.ub[6 + j] = hi;
  }

  // Tasks. CoM: the LIP's acceleration towards the desired ZMP, plus PD on the CoM reference.
  {
    model::comJacobian(model_, data, J_com_);
    const Eigen::Vector3d c = model::centerOfMass(data);
    const Eigen::Vector3d v = J_com_ * nu;
    Eigen::Vector3d a_star = P.com_kp * (ref.com_position - c) + P.com_kd * (ref.com_velocity - v);
    const double height = std::max(1e-3, c.z() - 0.5 * (ref.left_foot.translation().z() + ref.right_foot.translation().z()));
    a_star.head<2>() += model::kStandardGravity / height * (c.head<2>() - ref.zmp);
    a_star -= model::comBiasAcceleration(model_, data);
    const Eigen::Vector3d weight = Eigen::Vector3d::Constant(P.com_weight);
    addTask(J_com_, a_star, weight);
  }
  for (int k = 0; k < 2 && hands_on_; ++k) {
    const int frame = k == 0 ? frames_.left_hand : frames_.right_hand;
    const Eigen::Isometry3d X = model::framePose(model_, data, frame);
    model::frameJacobian(model_, data, frame, J6_);
    const Vector6d v = J6_ * nu;
    const Vector6d& a_ff = hand_accel_ff_[k];
    Vector6d a_star;
    a_star.head<3>() = a_ff.head<3>() + P.hand_kp * (hand_ref[k]->translation() - X.translation()) +
                       P.hand_kd * (hand_vel[k]->head<3>() - v.head<3>());
    a_star.tail<3>() = a_ff.tail<3>() - P.hand_kp * orientationError(X.linear(), hand_ref[k]->linear()) +
                       P.hand_kd * (hand_vel[k]->tail<3>() - v.tail<3>());
    a_star -= model::frameBiasAcceleration(model_, data, frame);
    addTask(J6_, a_star, P.hand_weight);
  }
  const int orient_frame[2] = {frames_.torso, frames_.head};
  const Eigen::Matrix3d* orient_ref[2] = {&ref.torso_orientation, &ref.head_orientation};
  const double w_orient[2] = {torso_on_ ? P.torso_weight : 0.0, neck_on_ ? P.neck_weight : 0.0};
  const double kp_orient[2] = {P.torso_kp, P.neck_kp}, kd_orient[2] = {P.torso_kd, P.neck_kd};
  for (int k = 0; k < 2; ++k) {
    if (w_orient[k] <= 0) continue;
    const Eigen::Matrix3d R = model::framePose(model_, data, orient_frame[k]).linear();
    model::frameJacobian(model_, data, orient_frame[k], J6_);
    const Eigen::Vector3d w = J6_.bottomRows<3>() * nu;
    const Eigen::Vector3d a_star = -kp_orient[k] * orientationError(R, *orient_ref[k]) - kd_orient[k] * w -
                                   model::frameBiasAcceleration(model_, data, orient_frame[k]).tail<3>();
    const Eigen::Vector3d weight = Eigen::Vector3d::Constant(w_orient[k]);
    addTask(J6_.bottomRows<3>(), a_star, weight);
  }
  // Posture on the joint block: s_ddot* = Kp (s_d - s) - Kd s_dot.
  qp_.H.diagonal().segment(6, n_) += posture_weight_;
  qp_.g.segment(6, n_) -= (posture_weight_.array() *
                           (P.posture_kp * (ref.posture - s).array() - P.posture_kd * nu.tail(n_).array()))
                              .matrix();

  for (int k = 0; k < 2; ++k) {
    prev_foot_velocity_[k] = *foot_vel[k];
    prev_hand_velocity_[k] = *hand_vel[k];
  }

  const qp::QpResult& r = solver_->solve(qp_, {qp::DataChange::Changed, qp::DataChange::Changed});
  if (r.x.size() == nx_) {
    nu_dot_ = r.x.head(nv_);
    f_ = r.x.tail(kForces);
    tau_.noalias() = M_.bottomRows(n_) * nu_dot_;
    tau_ += h_.tail(n_);
    tau_.noalias() -= Jc_.rightCols(n_).transpose() * f_;
    updateStatistics();
  }
  return r;
}

void TorqueWholeBodyQp::updateStatistics() {
  TorqueQpStatistics& st = stats_;
  st = {};
  for (int j = 0; j < n_; ++j)
    if (tau_max_[j] > 0) st.max_torque_ratio = std::max(st.max_torque_ratio, std::abs(tau_[j]) / tau_max_[j]);
  for (int foot = 0; foot < 2; ++foot) {
    double fn_sum = 0;
    for (int k = 0; k < kCorners; ++k) {
      const Eigen::Vector3d f = f_.segment<3>(3 * (foot * kCorners + k));
      // The pyramid is in the sole's axes; its ratio is the larger facet's.
      const Eigen::Vector3d nrm = qp_.A.block<1, 3>(kEqualities + kRowsPerCorner * (foot * kCorners + k) + 4,
                                                     nv_ + 3 * (foot * kCorners + k)).transpose();
      const double fn = f.dot(nrm);
      fn_sum += fn;
      if (fn > 1e-6) st.max_friction_ratio = std::max(st.max_friction_ratio, (f - fn * nrm).norm() / (mu_ * fn));
    }
    st.min_normal_force_n[foot] = fn_sum;
  }
  // Inequalities at a bound (relative 1e-7), rows and joint-acceleration bounds; forces fixed at zero
  // (an unloaded foot) are not counted.
  Ax_.noalias() = qp_.A * result().x;
  const Eigen::VectorXd& Ax = Ax_;
  auto at = [](double v, double b) { return std::isfinite(b) && std::abs(v - b) <= 1e-7 * (1 + std::abs(b)); };
  for (int i = kEqualities; i < n_rows_; ++i)
    if (at(Ax[i], qp_.lbA[i]) || at(Ax[i], qp_.ubA[i])) ++st.active_inequalities;
  for (int j = 6; j < nv_; ++j)
    if (at(result().x[j], qp_.lb[j]) || at(result().x[j], qp_.ub[j])) ++st.active_inequalities;
}

}  // namespace telewalk::control
