#include "teleop/vr_retargeting.hpp"

#include <cmath>
#include <stdexcept>

#include "io/config.hpp"

namespace telewalk::teleop {

namespace {
double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
}  // namespace

VrOptions VrOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  t.rejectUnknownKeys({"scale", "robot_arm_span_m", "recentre_yaw_rad", "smoothing_time_s", "left_hand_home_H",
                       "right_hand_home_H"});
  VrOptions o;
  o.scale = t.getDouble("scale", o.scale, Range::open(0, 5));
  o.robot_arm_span_m = t.getDouble("robot_arm_span_m", o.robot_arm_span_m, Range::open(0, 5));
  o.recentre_yaw_rad = t.getDouble("recentre_yaw_rad", o.recentre_yaw_rad, Range::open(0, M_PI));
  o.smoothing_time_s = t.getDouble("smoothing_time_s", o.smoothing_time_s, Range{0.001, 5});
  if (t.has("left_hand_home_H")) o.left_hand_home_H = Eigen::Map<const Eigen::Vector3d>(t.getDoubleArray("left_hand_home_H", 3, Range{-1, 1}).data());
  if (t.has("right_hand_home_H")) o.right_hand_home_H = Eigen::Map<const Eigen::Vector3d>(t.getDoubleArray("right_hand_home_H", 3, Range{-1, 1}).data());
  return o;
}

void MinJerkFilter3::reset(const Eigen::Vector3d& p) {
  p_ = p;
  v_.setZero();
  a_.setZero();
  active_ = false;
}

void MinJerkFilter3::setTarget(const Eigen::Vector3d& target) {
  // Quintic from (p, v, a) at 0 to (target, 0, 0) at T.
  const double T = T_, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  for (int i = 0; i < 3; ++i) {
    const double h = target[i] - p_[i];
    coeff_(i, 0) = p_[i];
    coeff_(i, 1) = v_[i];
    coeff_(i, 2) = 0.5 * a_[i];
    coeff_(i, 3) = (20 * h - (8 * v_[i] * T) - (3 * a_[i] * T2)) / (2 * T3);
    coeff_(i, 4) = (-30 * h + (14 * v_[i] * T) + (3 * a_[i] * T2)) / (2 * T4);
    coeff_(i, 5) = (12 * h - 6 * v_[i] * T - a_[i] * T2) / (2 * T5);
  }
  t_ = 0;
  active_ = true;
}

const Eigen::Vector3d& MinJerkFilter3::step(double dt) {
  if (!active_) return p_;
  t_ = std::min(t_ + dt, T_);
  const double t = t_, t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  for (int i = 0; i < 3; ++i) {
    const auto& c = coeff_.row(i);
    p_[i] = c[0] + c[1] * t + c[2] * t2 + c[3] * t3 + c[4] * t4 + c[5] * t5;
    v_[i] = c[1] + 2 * c[2] * t + 3 * c[3] * t2 + 4 * c[4] * t3 + 5 * c[5] * t4;
    a_[i] = 2 * c[2] + 6 * c[3] * t + 12 * c[4] * t2 + 20 * c[5] * t3;
  }
  if (t_ >= T_) active_ = false;
  return p_;
}

VrRetargeting::VrRetargeting(const VrOptions& options)
    : o_(options), left_(options.smoothing_time_s), right_(options.smoothing_time_s) {
  left_.reset(o_.left_hand_home_H);
  right_.reset(o_.right_hand_home_H);
}

void VrRetargeting::calibrate(double operator_arm_span_m) {
  if (!(operator_arm_span_m > 0.3 && operator_arm_span_m < 3.0))
    throw std::invalid_argument("VR calibration: operator arm span must be in (0.3, 3.0) m");
  o_.scale = o_.robot_arm_span_m / operator_arm_span_m;
}

void VrRetargeting::setRest(const VrSample& rest) {
  theta_ref_ = rest.user_yaw_rad;
  const Eigen::Matrix3d R_RV = Rz(-theta_ref_);
  rest_left_R_ = R_RV * (rest.V_T_left.translation() - rest.V_T_head.translation());
  rest_right_R_ = R_RV * (rest.V_T_right.translation() - rest.V_T_head.translation());
  initialised_ = true;
}

const RobotHandTargets& VrRetargeting::update(const VrSample& s, double dt) {
  if (!initialised_) setRest(s);
  // Re-centre the retargeting frame when the user has turned (walking on the treadmill).
  if (std::abs(wrap(s.user_yaw_rad - theta_ref_)) > o_.recentre_yaw_rad) theta_ref_ = s.user_yaw_rad;
  const Eigen::Matrix3d R_RV = Rz(-theta_ref_);  // eq. 2: R_T_Hu = [Rz(-theta) 0; 0 1] V_T_Hu
  // Eq. 3 with H_R_R = I (the robot head frame is x forward, z up like R) and positions relative to
  // the operator's rest offsets, scaled by the user ratio, added to the robot's home hand offsets.
  const Eigen::Vector3d dl = R_RV * (s.V_T_left.translation() - s.V_T_head.translation()) - rest_left_R_;
  const Eigen::Vector3d dr = R_RV * (s.V_T_right.translation() - s.V_T_head.translation()) - rest_right_R_;
  left_.setTarget(o_.left_hand_home_H + o_.scale * dl);
  right_.setTarget(o_.right_hand_home_H + o_.scale * dr);
  out_.H_T_left = Eigen::Isometry3d::Identity();
  out_.H_T_right = Eigen::Isometry3d::Identity();
  out_.H_T_left.translation() = left_.step(dt);
  out_.H_T_right.translation() = right_.step(dt);
  // Hand orientations follow the operator's, expressed in R (Hu_R_Hr = I for this robot).
  out_.H_T_left.linear() = R_RV * s.V_T_left.linear();
  out_.H_T_right.linear() = R_RV * s.V_T_right.linear();
  out_.neck = Eigen::Quaterniond(R_RV * s.V_T_head.linear()).normalized();
  return out_;
}

}  // namespace telewalk::teleop
