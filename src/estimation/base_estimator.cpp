#include "estimation/base_estimator.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

#include "io/config.hpp"
#include "model/stance.hpp"

namespace telewalk::estimation {

namespace {

Eigen::Matrix3d expSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity() + model::skew(w);
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d logSo3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const char* sourceName(BaseEstimatorOptions::Source s) {
  return s == BaseEstimatorOptions::Source::Plan ? "plan" : "imu-kinematics";
}

BaseEstimatorOptions BaseEstimatorOptions::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"source", "orientation_gain", "anchor_load_share"});
  BaseEstimatorOptions o;
  o.source = t.getChoice("source", "imu-kinematics", {"imu-kinematics", "plan"}) == "plan" ? Source::Plan
                                                                                            : Source::ImuKinematics;
  o.orientation_gain = t.getDouble("orientation_gain", o.orientation_gain, io::Range{0.0, 1e3});
  // Below 0.5, so that the new anchor does not hand the anchor straight back.
  o.anchor_load_share = t.getDouble("anchor_load_share", o.anchor_load_share, io::Range{0.0, 0.5, false, true});
  return o;
}

BaseEstimator::BaseEstimator(const model::RobotDescription& robot, const BaseEstimatorOptions& options)
    : robot_(robot), options_(options), data_(robot.model), nu_(Eigen::VectorXd::Zero(robot.model.nv())),
      J_(6, robot.model.nv()) {}

void BaseEstimator::reset(const Eigen::Ref<const Eigen::VectorXd>& s, int stance, const Eigen::Isometry3d& X_W_sole) {
  stance_ = stance;
  anchor_ = stance;
  X_W_anchor_ = X_W_sole;
  X_WB_ = model::basePoseFromFrame(robot_.model, data_, s, soleFrame(stance), X_W_sole);
  nu_.setZero();
  stance_switches_ = 0;
  have_orientation_ = false;
  last_imu_time_s_ = -1;
  last_gyro_B_.setZero();
}

void BaseEstimator::update(const io::RobotMeasurement& m, const bool contact[2],
                           const Eigen::Isometry3d X_W_plan_sole[2], double dt_s) {
  const model::RobotModel& model = robot_.model;
  const auto& s = m.joint_positions;
  const int n = model.nJoints();
  // Stance: the one foot in contact; in double (or no) support the previous stance foot stays.
  int stance = stance_;
  if (contact[0] != contact[1]) stance = contact[0] ? 0 : 1;
  if (options_.source == BaseEstimatorOptions::Source::Plan) {
    if (stance != stance_) ++stance_switches_;
    stance_ = stance;
  }
  const int sole = soleFrame(stance_);
  // The anchor: the one foot down, or in double support the other foot once the anchor's share of the
  // load falls below anchor_load_share.
  int anchor = anchor_;
  if (contact[0] != contact[1]) {
    anchor = contact[0] ? 0 : 1;
  } else if (contact[0] && options_.anchor_load_share > 0) {
    const double f_anchor = (anchor_ == 0 ? m.left_foot_wrench : m.right_foot_wrench)[2];
    const double f_other = (anchor_ == 0 ? m.right_foot_wrench : m.left_foot_wrench)[2];
    if (std::isfinite(f_anchor) && std::isfinite(f_other) && f_anchor + f_other > 0 &&
        f_anchor < options_.anchor_load_share * (f_anchor + f_other))
      anchor = 1 - anchor_;
  }
  const int anchor_sole = soleFrame(anchor_);
  if (options_.source == BaseEstimatorOptions::Source::Plan) {
    X_WB_ = model::basePoseFromFrame(model, data_, s, sole, X_W_plan_sole[stance_]);
    model::frameJacobian(model, data_, sole, J_);
    nu_.tail(n) = m.joint_velocities;
    Eigen::Matrix<double, 6, 1> rhs;
    rhs.noalias() = -J_.rightCols(n) * m.joint_velocities;
    const Eigen::Matrix<double, 6, 6> Jb = J_.leftCols<6>();  // fixed size: the LU allocates nothing
    nu_.head<6>() = Jb.partialPivLu().solve(rhs);
    return;
  }

  // Orientation: integrate the gyroscope, pull towards the IMU's orientation.
  const bool imu = m.imu.valid && m.imu.orientation_WB.coeffs().allFinite() && m.imu.angular_velocity_B.allFinite();
  Eigen::Matrix3d R = X_WB_.linear();
  if (imu) {
    const Eigen::Matrix3d R_imu = m.imu.orientation_WB.normalized().toRotationMatrix();
    if (!have_orientation_) {
      R = R_imu;
      have_orientation_ = true;
    } else {
      R = R * expSo3(0.5 * (m.imu.angular_velocity_B + last_gyro_B_) * dt_s);  // trapezoidal
      if (m.imu.time_s != last_imu_time_s_) {
        const double k = std::min(1.0, options_.orientation_gain * dt_s);
        R = R * expSo3(k * logSo3(R.transpose() * R_imu));
      }
    }
    last_imu_time_s_ = m.imu.time_s;
    last_gyro_B_ = m.imu.angular_velocity_B;
  } else {
    // No IMU: the stance sole keeps its orientation.
    model::forwardKinematics(model, data_, Eigen::Isometry3d::Identity(), s);
    R = X_W_anchor_.linear() * model::framePose(model, data_, anchor_sole).linear().transpose();
  }
  // Position: the anchor sole's point under its measured centre of pressure stays where the last
  // estimate had it. A flat foot is held whatever that point; a foot rolling over its toe or heel
  // pivots about the edge that carries the load, as it does.
  const io::Wrench& w = anchor_ == 0 ? m.left_foot_wrench : m.right_foot_wrench;
  const model::SoleRectangle& rect = robot_.contact.sole[anchor_];
  Eigen::Vector3d p_S(0, 0, rect.z);
  if (w.allFinite() && w[2] > 1.0) {
    p_S.x() = std::clamp(-w[4] / w[2], rect.x_min, rect.x_max);
    p_S.y() = std::clamp(w[3] / w[2], rect.y_min, rect.y_max);
  }
  const Eigen::Vector3d p_W = X_W_anchor_ * p_S;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  model::forwardKinematics(model, data_, X, s);
  X.translation() = p_W - model::framePose(model, data_, anchor_sole) * p_S;
  X_WB_ = X;
  model::forwardKinematics(model, data_, X_WB_, s);
  X_W_anchor_ = model::framePose(model, data_, anchor_sole);
  // A new anchor takes effect now, held where this estimate puts it.
  if (anchor != anchor_) {
    anchor_ = anchor;
    X_W_anchor_ = model::framePose(model, data_, soleFrame(anchor_));
  }

  // Velocity: the stance sole at rest. Linear rows of its Jacobian: v_B + J_w omega + J_s s_dot = 0.
  model::frameJacobian(model, data_, sole, J_);
  // A stance change takes effect now: this cycle's base still stood on the old stance sole, and the new
  // one is held where this estimate puts it.
  if (stance != stance_) {
    ++stance_switches_;
    stance_ = stance;
  }
  nu_.tail(n) = m.joint_velocities;
  if (imu) {
    const Eigen::Vector3d omega = R * m.imu.angular_velocity_B;
    Eigen::Vector3d v;
    v.noalias() = -J_.block(0, 6, 3, n) * m.joint_velocities;
    v.noalias() -= J_.block<3, 3>(0, 3) * omega;
    nu_.head<3>() = v;
    nu_.segment<3>(3) = omega;
  } else {
    Eigen::Matrix<double, 6, 1> rhs;
    rhs.noalias() = -J_.rightCols(n) * m.joint_velocities;
    const Eigen::Matrix<double, 6, 6> Jb = J_.leftCols<6>();  // fixed size: the LU allocates nothing
    nu_.head<6>() = Jb.partialPivLu().solve(rhs);
  }
}

}  // namespace telewalk::estimation
