#pragma once
// The controller alone, without a simulator, for timing: an ideal robot whose joints are exactly the
// previous references (velocities their difference over the period) and whose feet in contact (the
// plan's, when given) share the weight, so the contact detector sees the steps. Shared by bench_controller and runtime::runIdealCycles (`telewalk deploy`, `telewalk bench budget`).
#include <Eigen/Core>

#include "control/walking_controller.hpp"
#include "io/robot_interface.hpp"

namespace telewalk::control {

class IdealRobot {
 public:
  IdealRobot(const model::RobotDescription& robot, double period_s);
  const io::RobotMeasurement& measurement() const { return m_; }
  /// The robot reaches q_ref by the next cycle; `feet_contact` (left, right; e.g. the controller's
  /// telemetry of the plan) says which feet carry the weight (null: both).
  void apply(const Eigen::VectorXd& q_ref, const bool* feet_contact = nullptr);

 private:
  io::RobotMeasurement m_;
  double dt_, weight_n_;
};

}  // namespace telewalk::control
