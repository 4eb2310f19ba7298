#include "control/ideal_robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace telewalk::control {

IdealRobot::IdealRobot(const model::RobotDescription& robot, double period_s)
    : dt_(period_s), weight_n_(robot.model.totalMass() * 9.81) {
  m_.joint_positions = robot.home_posture;
  m_.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  m_.left_foot_wrench << 0, 0, robot.model.totalMass() * 9.81 / 2, 0, 0, 0;
  m_.right_foot_wrench = m_.left_foot_wrench;
}

void IdealRobot::apply(const Eigen::VectorXd& q_ref, const bool* feet_contact) {
  const bool on[2] = {feet_contact == nullptr || feet_contact[0], feet_contact == nullptr || feet_contact[1]};
  const int n_on = std::max(1, (on[0] ? 1 : 0) + (on[1] ? 1 : 0));
  m_.left_foot_wrench[2] = on[0] ? weight_n_ / n_on : 0.0;
  m_.right_foot_wrench[2] = on[1] ? weight_n_ / n_on : 0.0;
  m_.time_s += dt_;
  m_.joint_velocities = (q_ref - m_.joint_positions) / dt_;
  m_.joint_positions = q_ref;
}

}  // namespace telewalk::control
