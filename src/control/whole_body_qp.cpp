#include "control/whole_body_qp.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "io/config.hpp"

namespace telewalk::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Bounds that keep the QP's numbers finite (1e308 made NaN of the cost and crashed the solve): a
// first-order gain [1/s] above 1/dt overshoots in one period, and the shortest period accepted is
// 1e-4 s; weights are relative, a ratio of 1e6 to the regularization's is already numerically stiff.
constexpr double kMaxGain = 1e4, kMaxWeight = 1e6;

Vector6d readWeight6(const io::ConfigTable& t, std::string_view key, const Vector6d& fallback) {
  if (!t.has(key)) return fallback;
  const auto v = t.getDoubleArray(key, 6, io::Range::between(0.0, kMaxWeight));
  return Eigen::Map<const Vector6d>(v.data());
}

}  // namespace

WholeBodyQpParams WholeBodyQpParams::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  if (t.has("posture_by_joint"))
    t.fail("posture_by_joint", "posture weights per joint belong to the robot: set posture_weight / posture_gain "
                               "in its [joint_groups.*] tables of the robot TOML");
  t.rejectUnknownKeys({"com_kp", "com_ki", "foot_kp", "foot_ki", "foot_kw", "hand_kp", "hand_ki", "hand_kw",
                       "hand_weight_standing", "hand_weight_walking", "hand_blend_time_s", "torso_weight",
                       "torso_kw", "neck_weight", "neck_kw", "posture_weight", "posture_gain",
                       "regularization", "joint_position_limits", "limit_margin_rad", "velocity_limit_scale",
                       "integral_limit", "eliminate_base"});
  WholeBodyQpParams p;
  // Gains are inverse time constants of first-order error dynamics: they must be positive, and a
  // gain above 1/dt would overshoot in one period (kMaxGain: 1 / the shortest period accepted).
  const Range gain{0.0, kMaxGain, true, false}, integral_gain = Range::between(0.0, kMaxGain),
      weight = Range::between(0.0, kMaxWeight);
  p.com_kp = t.getDouble("com_kp", p.com_kp, gain);
  p.com_ki = t.getDouble("com_ki", p.com_ki, integral_gain);
  p.foot_kp = t.getDouble("foot_kp", p.foot_kp, gain);
  p.foot_ki = t.getDouble("foot_ki", p.foot_ki, integral_gain);
  p.foot_kw = t.getDouble("foot_kw", p.foot_kw, gain);
  p.hand_kp = t.getDouble("hand_kp", p.hand_kp, gain);
  p.hand_ki = t.getDouble("hand_ki", p.hand_ki, integral_gain);
  p.hand_kw = t.getDouble("hand_kw", p.hand_kw, gain);
  p.hand_weight_standing = readWeight6(t, "hand_weight_standing", p.hand_weight_standing);
  p.hand_weight_walking = readWeight6(t, "hand_weight_walking", p.hand_weight_walking);
  p.hand_blend_time_s = t.getDouble("hand_blend_time_s", p.hand_blend_time_s, Range::nonNegative());
  p.torso_weight = t.getDouble("torso_weight", p.torso_weight, weight);
  p.torso_kw = t.getDouble("torso_kw", p.torso_kw, gain);
  p.neck_weight = t.getDouble("neck_weight", p.neck_weight, weight);
  p.neck_kw = t.getDouble("neck_kw", p.neck_kw, gain);
  p.posture_weight = t.getDouble("posture_weight", p.posture_weight, Range{0.0, kMaxWeight, true, false});
  p.posture_gain = t.getDouble("posture_gain", p.posture_gain, integral_gain);
  p.regularization = t.getDouble("regularization", p.regularization, Range{1e-12, 1.0});
  p.joint_position_limits = t.getBool("joint_position_limits", p.joint_position_limits);
  p.limit_margin_rad = t.getDouble("limit_margin_rad", p.limit_margin_rad, Range{0, 0.2});
  p.velocity_limit_scale = t.getDouble("velocity_limit_scale", p.velocity_limit_scale, Range{0.01, 1.0});
  p.integral_limit = t.getDouble("integral_limit", p.integral_limit, Range::nonNegative());
  p.eliminate_base = t.getBool("eliminate_base", p.eliminate_base);
  return p;
}

Eigen::Vector3d orientationError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_star) {
  const Eigen::Matrix3d A = R * R_star.transpose();
  // vee(sk(A)) = 1/2 (A32 - A23, A13 - A31, A21 - A12)
  return 0.5 * Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

WholeBodyQp::WholeBodyQp(const model::RobotDescription& robot, const WholeBodyQpParams& params,
                         std::unique_ptr<qp::QpSolver> solver)
    : model_(robot.model), frames_(robot.frames), params_(params), solver_(std::move(solver)),
      n_(robot.model.nJoints()), nv_(robot.model.nv()), nx_(params.eliminate_base ? n_ : nv_) {
  if (!solver_) throw std::invalid_argument("WholeBodyQp: no solver");
  qp_.resize(nx_, numEqualities());
  solver_->reserve(nx_, numEqualities());
  J6_.resize(6, nv_);
  WJ_.resize(6, nx_);
  Jr_.resize(6, nx_);
  K_.setZero(6, n_);
  nu_.setZero(nv_);
  J_com_.resize(3, nv_);
  posture_weight_.resize(n_);
  posture_gain_.resize(n_);
  // Posture weights and gains per joint from the robot TOML's groups; joints in no group (or groups
  // that set none) get the [whole_body_qp] defaults.
  for (int j = 0; j < n_; ++j) {
    posture_weight_[j] = params_.posture_weight;
    posture_gain_[j] = params_.posture_gain;
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[j];
    if (g < 0) continue;
    if (robot.groups[g].posture_weight > 0) posture_weight_[j] = robot.groups[g].posture_weight;
    if (robot.groups[g].posture_gain >= 0) posture_gain_[j] = robot.groups[g].posture_gain;
  }
  s_lo_ = model_.lowerLimits().array() + params_.limit_margin_rad;
  s_hi_ = model_.upperLimits().array() - params_.limit_margin_rad;
  // Velocity limits with placeholders replaced by the robot description's caps.
  v_max_ = (robot.velocity_limits.size() == n_ ? robot.velocity_limits : model_.velocityLimits()) *
           params_.velocity_limit_scale;
  using model::JointRole;
  hands_on_ = frames_.left_hand >= 0 && frames_.right_hand >= 0 && robot.hasRole(JointRole::Arm);
  neck_on_ = frames_.head >= 0 && robot.hasRole(JointRole::Neck);
  torso_on_ = frames_.torso >= 0 && robot.hasRole(JointRole::Torso);
}

void WholeBodyQp::reset() {
  int_com_.setZero();
  for (auto* v : {&int_foot_[0], &int_foot_[1], &int_hand_[0], &int_hand_[1]}) v->setZero();
  hand_blend_ = 0;
  solver_->resetWarmStart();
}

void WholeBodyQp::reduceRows(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& v) {
  const Eigen::Index r = J.rows();
  if (!params_.eliminate_base) {
    Jr_.topRows(r) = J;
    vr_.head(r) = v;
    return;
  }
  // J nu = J_b (K s_dot + t) + J_s s_dot.
  Jr_.topRows(r) = J.rightCols(n_);
  Jr_.topRows(r).noalias() += J.leftCols<6>() * K_;
  vr_.head(r) = v;
  vr_.head(r).noalias() -= J.leftCols<6>() * t_;
}

void WholeBodyQp::addSoftTask(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& v_star,
                              const Eigen::Ref<const Eigen::VectorXd>& weight) {
  const Eigen::Index r = J.rows();
  reduceRows(J, v_star);
  WJ_.topRows(r).noalias() = weight.asDiagonal() * Jr_.topRows(r);
  qp_.H.noalias() += Jr_.topRows(r).transpose() * WJ_.topRows(r);
  qp_.g.noalias() -= WJ_.topRows(r).transpose() * vr_.head(r);
}

const qp::QpResult& WholeBodyQp::solve(const model::RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                                       const WholeBodyQpReferences& ref, double dt_s) {
  const double ilim = params_.integral_limit;
  auto integrate = [&](Eigen::Vector3d& acc, const Eigen::Vector3d& e) {
    acc = (acc + e * dt_s).cwiseMax(-ilim).cwiseMin(ilim);
  };
  const bool elim = params_.eliminate_base;
  const int js = elim ? 0 : 6;  // first joint column of the QP

  // Feet first: with elimination the left foot's rows define v_B = K s_dot + t.
  const Eigen::Isometry3d* foot_ref[2] = {&ref.left_foot, &ref.right_foot};
  const Vector6d* foot_vel[2] = {&ref.left_foot_velocity, &ref.right_foot_velocity};
  const int foot_frame[2] = {frames_.left_sole, frames_.right_sole};
  // The paper's pose-task velocity: feed-forward - [Kp e_p + Ki int e_p; K_w sk(R R*')^vee].
  auto poseTaskVelocity = [&](int frame, const Eigen::Isometry3d& X_ref, const Vector6d& v_ff, double kp, double ki,
                              double kw, Eigen::Vector3d& integral) {
    const Eigen::Isometry3d X = model::framePose(model_, data, frame);
    const Eigen::Vector3d e_p = X.translation() - X_ref.translation();
    integrate(integral, e_p);
    Vector6d v;
    v.head<3>() = v_ff.head<3>() - kp * e_p - ki * integral;
    v.tail<3>() = v_ff.tail<3>() - kw * orientationError(X.linear(), X_ref.linear());
    return v;
  };
  Vector6d v_foot[2];
  for (int f = 0; f < 2; ++f) {
    v_foot[f] = poseTaskVelocity(foot_frame[f], *foot_ref[f], *foot_vel[f], params_.foot_kp, params_.foot_ki,
                                 params_.foot_kw, int_foot_[f]);
  }

  qp_.H.setZero();
  qp_.g.setZero();
  if (elim) {
    model::frameJacobian(model_, data, foot_frame[0], J6_);
    base_lu_.compute(J6_.leftCols<6>());
    K_ = base_lu_.solve(J6_.rightCols(n_));
    K_ = -K_;
    t_ = base_lu_.solve(v_foot[0]);
    // eps/2 |nu|^2 = eps/2 (|K s_dot + t|^2 + |s_dot|^2).
    qp_.H.noalias() = params_.regularization * K_.transpose() * K_;
    qp_.H.diagonal().array() += params_.regularization;
    qp_.g.noalias() = params_.regularization * K_.transpose() * t_;
  } else {
    qp_.H.diagonal().setConstant(params_.regularization);
  }
  // Postural task on the joint block. s_dot* = -Ks (s - s_d): the cost -(s_dot*)' Lambda s_dot
  // contributes g = -Lambda s_dot*.
  qp_.H.diagonal().segment(js, n_) += posture_weight_;
  qp_.g.segment(js, n_) += (posture_weight_.array() * posture_gain_.array() * (s - ref.posture).array()).matrix();

  // Hard equalities: CoM (rows 0-2), then the feet (3-8 left, 9-14 right; with elimination only
  // the right foot, rows 3-8).
  Eigen::Vector3d e_com = model::centerOfMass(data) - ref.com_position;
  integrate(int_com_, e_com);
  model::comJacobian(model_, data, J_com_);
  Eigen::Vector3d v_com = ref.com_velocity - params_.com_kp * e_com - params_.com_ki * int_com_;
  reduceRows(J_com_, v_com);
  qp_.A.topRows(3) = Jr_.topRows(3);
  qp_.lbA.head<3>() = vr_.head<3>();
  qp_.ubA.head<3>() = vr_.head<3>();
  for (int f = elim ? 1 : 0, row = 3; f < 2; ++f, row += 6) {
    model::frameJacobian(model_, data, foot_frame[f], J6_);
    reduceRows(J6_, v_foot[f]);
    qp_.A.middleRows(row, 6) = Jr_;
    qp_.lbA.segment<6>(row) = vr_;
    qp_.ubA.segment<6>(row) = vr_;
  }

  // Soft tasks.
  const double blend_rate = params_.hand_blend_time_s > 0 ? dt_s / params_.hand_blend_time_s : 1.0;
  hand_blend_ = std::clamp(hand_blend_ + (ref.walking ? blend_rate : -blend_rate), 0.0, 1.0);
  const Vector6d w_hand = (1 - hand_blend_) * params_.hand_weight_standing + hand_blend_ * params_.hand_weight_walking;
  const Eigen::Isometry3d* hand_ref[2] = {&ref.left_hand, &ref.right_hand};
  const Vector6d* hand_vel[2] = {&ref.left_hand_velocity, &ref.right_hand_velocity};
  const int hand_frame[2] = {frames_.left_hand, frames_.right_hand};
  for (int h = 0; h < 2 && hands_on_; ++h) {
    const Vector6d v = poseTaskVelocity(hand_frame[h], *hand_ref[h], *hand_vel[h], params_.hand_kp, params_.hand_ki,
                                        params_.hand_kw, int_hand_[h]);
    model::frameJacobian(model_, data, hand_frame[h], J6_);
    addSoftTask(J6_, v, w_hand);
  }
  const std::pair<int, const Eigen::Matrix3d*> orient[2] = {{frames_.torso, &ref.torso_orientation},
                                                            {frames_.head, &ref.head_orientation}};
  const double w_orient[2] = {torso_on_ ? params_.torso_weight : 0.0, neck_on_ ? params_.neck_weight : 0.0};
  const double k_orient[2] = {params_.torso_kw, params_.neck_kw};
  for (int k = 0; k < 2; ++k) {
    if (w_orient[k] <= 0) continue;
    const Eigen::Matrix3d R = model::framePose(model_, data, orient[k].first).linear();
    const Eigen::Vector3d w_star = -k_orient[k] * orientationError(R, *orient[k].second);
    model::frameJacobian(model_, data, orient[k].first, J6_);
    const Eigen::Vector3d weight = Eigen::Vector3d::Constant(w_orient[k]);
    addSoftTask(J6_.bottomRows(3), w_star, weight);
  }

  // Bounds: base free (when it is a variable); joints within velocity limits and, over one period,
  // within their range.
  if (!elim) {
    qp_.lb.head<6>().setConstant(-kInf);
    qp_.ub.head<6>().setConstant(kInf);
  }
  for (int j = 0; j < n_; ++j) {
    double lo = -v_max_[j], hi = v_max_[j];
    if (params_.joint_position_limits) {
      lo = std::max(lo, (s_lo_[j] - s[j]) / dt_s);
      hi = std::min(hi, (s_hi_[j] - s[j]) / dt_s);
      // Far outside the range (more than v_max * dt): return towards it at the velocity limit.
      if (lo > hi) (s[j] > s_hi_[j] ? hi : lo) = (s[j] > s_hi_[j] ? lo : hi);
    }
    qp_.lb[js + j] = lo;
    qp_.ub[js + j] = hi;
  }
  // H and A are rebuilt every cycle: say so, so that the backend neither compares nor caches them.
  const qp::QpResult& r = solver_->solve(qp_, {qp::DataChange::Changed, qp::DataChange::Changed});
  if (r.x.size() != nx_) {  // no solution at all (a backend that refused the data): no motion, never a read past it
    nu_.setZero();
    return r;
  }
  if (elim) {
    nu_.tail(n_) = r.x;
    nu_.head<6>() = t_;
    nu_.head<6>().noalias() += K_ * r.x;
  } else {
    nu_ = r.x;
  }
  return r;
}

}  // namespace telewalk::control
