#include "model/stance.hpp"

#include <cmath>

namespace telewalk::model {

Eigen::Isometry3d basePoseFromFrame(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& s,
                                    int frame, const Eigen::Isometry3d& X_W_frame) {
  forwardKinematics(model, data, Eigen::Isometry3d::Identity(), s);
  const Eigen::Isometry3d X_B_frame = framePose(model, data, frame);
  const Eigen::Isometry3d X_WB = X_W_frame * X_B_frame.inverse();
  forwardKinematics(model, data, X_WB, s);
  return X_WB;
}

Eigen::Matrix3d yawOnly(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(std::atan2(R(1, 0), R(0, 0)), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace telewalk::model
