#include "runtime/ideal_cycles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "control/ideal_robot.hpp"

namespace telewalk::runtime {

IdealCycleRun runIdealCycles(const model::RobotDescription& robot, const control::WalkingControllerOptions& options,
                             std::unique_ptr<qp::QpSolver> solver, const IdealCycleOptions& o) {
  const double dt = options.layers.trajectory.control_period_s;
  // The ideal robot has no ground: its foot wrenches are made up (the weight split evenly between the
  // plan's contact feet), so the foot stabilizer would chase errors no robot has; with it on, the IK
  // drifted into unsolvable references (23 of 2000 cycles held in the deploy check). It is off here,
  // so these cycle times leave its update out.
  control::WalkingControllerOptions ideal_options = options;
  ideal_options.foot_stabilizer.enabled = false;
  control::WalkingController ctl(robot, ideal_options, std::move(solver));
  control::IdealRobot ideal(robot, dt);
  ctl.reset(ideal.measurement());
  const Eigen::Vector3d start = ctl.midFeetFrame(ideal.measurement().time_s).translation();
  std::unique_ptr<ControlWorker> worker;
  if (o.worker) worker = std::make_unique<ControlWorker>(ctl, *o.worker);
  // Position references, or in torque mode the torque command whose position (where the QP's
  // accelerations take the joints in one period) the ideal robot then reaches.
  control::JointCommand joint_command;
  joint_command.resize(robot.model.nJoints());
  IdealCycleRun run;
  run.cycle_us.reserve(static_cast<std::size_t>(o.cycles));
  const int goal_every = std::max(1, static_cast<int>(std::lround(o.goal_every_s / dt)));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(dt));
  const auto first = std::chrono::steady_clock::now() + period;
  for (int k = 0; k < o.cycles; ++k) {
    if (o.paced) {
      const auto due = first + k * period;
      if (std::chrono::steady_clock::now() > due + period) ++run.late_starts;
      std::this_thread::sleep_until(due);
    }
    // One thread: replanning runs between cycles, outside the timed step. On a worker, setCommand()
    // only queues the command, and that is timed with the step.
    const bool command = k % goal_every == std::min(50, goal_every - 1);
    const trajectory::PlannerCommand goal = trajectory::PlannerCommand::goal(0.6, 0.0);
    if (command && !worker) ctl.setCommand(goal, ideal.measurement().time_s);
    const auto t0 = std::chrono::steady_clock::now();
    if (command && worker) ctl.setCommand(goal, ideal.measurement().time_s);
    const bool ok = ctl.step(ideal.measurement(), joint_command);
    run.cycle_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (!ok) ++run.held;
    ideal.apply(joint_command.position, ctl.telemetry().feet_contact);
  }
  if (worker) run.worker_realtime = worker->realtimeSummary();
  worker.reset();  // joined before the controller's counters are read
  run.worker = ctl.workerStats();
  run.planned_advance_m = (ctl.midFeetFrame(ideal.measurement().time_s).translation() - start).norm();
  return run;
}

}  // namespace telewalk::runtime
