#pragma once
// Floating-base kinematics on a RobotModel: frame poses, frame and CoM Jacobians, bias accelerations.
//
// Velocity representation ("mixed"): nu = (v_B, omega_B, s_dot), size nv = 6 + n, with v_B = d/dt p_WB
// and omega_B the base angular velocity, both in W. A frame Jacobian J_F (6 x nv) maps nu to
// (d/dt p_WF, omega_F), linear rows first, both expressed in W. Its bias J_F_dot * nu is the classical
// acceleration of the frame origin (and the angular acceleration) when nu_dot = 0.
//
// Usage: RobotData data(model);  forwardKinematics(model, data, X_WB, s);  then any of the queries.
// Queries read what forwardKinematics stored; bias accelerations also need forwardVelocities.
// Nothing here allocates after RobotData's construction.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "model/robot_model.hpp"

namespace telewalk::model {

/// Every buffer the kinematics algorithms write, sized once from a model. One per thread.
struct RobotData {
  explicit RobotData(const RobotModel& model);

  // Per body, filled by forwardKinematics.
  std::vector<Eigen::Matrix3d> R_WB;   ///< body orientation in W
  std::vector<Eigen::Vector3d> p_WB;   ///< body origin in W (on the joint axis for non-base bodies)
  std::vector<Eigen::Vector3d> axis_W; ///< joint axis in W (unused for the base)
  // Subtree mass and centre of mass, filled by forwardKinematics (used by the CoM Jacobian).
  std::vector<double> subtree_mass;
  std::vector<Eigen::Vector3d> subtree_com_W;
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  double mass = 0;

  // Per body, filled by forwardVelocities (nu given, nu_dot = 0).
  std::vector<Eigen::Vector3d> omega_W;       ///< body angular velocity
  std::vector<Eigen::Vector3d> v_origin_W;    ///< velocity of the body origin
  std::vector<Eigen::Vector3d> alpha_bias_W;  ///< angular acceleration bias
  std::vector<Eigen::Vector3d> a_bias_W;      ///< origin acceleration bias
  bool velocities_valid = false;
};

/// Body poses, world joint axes, subtree masses and the CoM for base pose X_WB and joints s (size n).
/// @pre s.size() == model.nJoints() (asserted in debug builds).
void forwardKinematics(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                       const Eigen::Ref<const Eigen::VectorXd>& s);

/// Velocity quantities for nu (size nv) at the configuration of the last forwardKinematics.
void forwardVelocities(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& nu);

/// Pose of frame f in W. @pre forwardKinematics.
Eigen::Isometry3d framePose(const RobotModel& model, const RobotData& data, int frame);

/// J (6 x nv, overwritten): (d/dt p_WF, omega_F) = J nu, in W. @pre forwardKinematics.
void frameJacobian(const RobotModel& model, const RobotData& data, int frame, Eigen::Ref<Eigen::MatrixXd> J);

/// J_dot * nu for frame f: (linear acceleration of the origin, angular acceleration) at nu_dot = 0.
/// @pre forwardVelocities.
Eigen::Matrix<double, 6, 1> frameBiasAcceleration(const RobotModel& model, const RobotData& data, int frame);

/// Centre of mass in W and total mass, as computed by forwardKinematics.
inline const Eigen::Vector3d& centerOfMass(const RobotData& data) { return data.com_W; }

/// J (3 x nv, overwritten): d/dt com = J nu. @pre forwardKinematics.
void comJacobian(const RobotModel& model, const RobotData& data, Eigen::Ref<Eigen::MatrixXd> J);

/// J_com_dot * nu. @pre forwardVelocities.
Eigen::Vector3d comBiasAcceleration(const RobotModel& model, const RobotData& data);

/// Skew-symmetric matrix with skew(a) b = a x b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

}  // namespace telewalk::model
