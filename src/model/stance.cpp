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

namespace telewalk::model {

void integrateConfiguration(Eigen::Isometry3d& X_WB, Eigen::Ref<Eigen::VectorXd> s,
                            const Eigen::Ref<const Eigen::VectorXd>& nu, double dt) {
  X_WB.translation() += dt * nu.head<3>();
  const Eigen::Vector3d w = dt * nu.segment<3>(3);
  const double a = w.norm();
  if (a > 1e-15) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, w / a).toRotationMatrix() * X_WB.linear();
    // Re-orthonormalise so that rounding never accumulates over a long run.
    X_WB.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  }
  s += dt * nu.tail(s.size());
}

}  // namespace telewalk::model
