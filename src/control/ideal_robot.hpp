#pragma once
// The controller alone, without a simulator, for timing: an ideal robot whose joints are exactly the
// previous references (velocities their difference over the period) and whose feet in contact (the
// plan's, when given) share the weight, so the contact detector sees the steps. Shared by bench_controller, `telewalk deploy` and `telewalk bench budget`.
#include <Eigen/Core>
#include <memory>
#include <vector>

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

struct IdealCycleRun {
  std::vector<double> cycle_us;  ///< WalkingController::step wall time per cycle
  long held = 0;                 ///< cycles whose references were held (QP not solved)
};

/// `cycles` control cycles on the ideal robot at options' period, walking forward (a new 0.6 m goal
/// every goal_every_s; replanning is outside the timed step, as on the robot).
IdealCycleRun runIdealCycles(const model::RobotDescription& robot, const WalkingControllerOptions& options,
                             std::unique_ptr<qp::QpSolver> solver, int cycles, double goal_every_s = 3.0);

}  // namespace telewalk::control
