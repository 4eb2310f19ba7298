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

IdealCycleRun runIdealCycles(const model::RobotDescription& robot, const WalkingControllerOptions& options,
                             std::unique_ptr<qp::QpSolver> solver, int cycles, double goal_every_s) {
  const double dt = options.layers.trajectory.control_period_s;
  WalkingController ctl(robot, options, std::move(solver));
  IdealRobot ideal(robot, dt);
  ctl.reset(ideal.measurement());
  Eigen::VectorXd q_ref(robot.model.nJoints());
  IdealCycleRun run;
  run.cycle_us.reserve(static_cast<std::size_t>(cycles));
  const int goal_every = std::max(1, static_cast<int>(std::lround(goal_every_s / dt)));
  for (int k = 0; k < cycles; ++k) {
    if (k % goal_every == std::min(50, goal_every - 1))
      ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), ideal.measurement().time_s);
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = ctl.step(ideal.measurement(), q_ref);
    run.cycle_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (!ok) ++run.held;
    ideal.apply(q_ref, ctl.telemetry().feet_contact);
  }
  return run;
}

}  // namespace telewalk::control
