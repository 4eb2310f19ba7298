#pragma once
// Base pose from a frame whose pose is known: what legged odometry and the initial stance need.
#include <Eigen/Geometry>

#include "model/kinematics.hpp"

namespace telewalk::model {

/// The base pose X_WB that puts frame `frame` at X_W_frame for joint positions s. Overwrites `data`
/// with the kinematics at the returned pose.
Eigen::Isometry3d basePoseFromFrame(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                                    int frame, const Eigen::Isometry3d& X_W_frame);

/// Rotation about z only, with the yaw of R (the heading of a frame).
Eigen::Matrix3d yawOnly(const Eigen::Matrix3d& R);

}  // namespace telewalk::model

namespace telewalk::model {

/// Moves (X_WB, s) along nu (mixed representation) for dt: p += v dt, R = exp(omega dt) R, s += s_dot dt.
void integrateConfiguration(Eigen::Isometry3d& X_WB, Eigen::Ref<Eigen::VectorXd> s,
                            const Eigen::Ref<const Eigen::VectorXd>& nu, double dt);

}  // namespace telewalk::model
