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
