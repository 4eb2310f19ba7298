#pragma once
/// @file ideal_cycles.hpp
/// The controller's cycle time without a simulator (control::IdealRobot: the joints reach the
/// references by the next cycle), in either arrangement of the robot's computer: one thread, or the
/// loop plus a ControlWorker for replanning and the DCM MPC. Used by `telewalk bench budget` and
/// `telewalk deploy`.
#include <memory>
#include <optional>
#include <vector>

#include "control/walking_controller.hpp"
#include "runtime/control_worker.hpp"

namespace telewalk::runtime {

struct IdealCycleOptions {
  int cycles = 1000;
  double goal_every_s = 3.0;  ///< a new 0.6 m goal this often (replanning is outside the timed step, as on the robot)
  /// With a value: replanning and the MPC on a worker thread with these settings.
  std::optional<ControlWorkerOptions> worker;
  /// Each cycle starts at its period's start in wall time, as on the robot (a late cycle starts at
  /// once). The worker arrangement needs it: unpaced, the loop's time runs ahead of the worker's.
  bool paced = false;
};

struct IdealCycleRun {
  std::vector<double> cycle_us;  ///< WalkingController::step wall time per cycle (plus setCommand on its cycle)
  long held = 0;                 ///< cycles whose references were held (QP not solved)
  control::WorkerStats worker;   ///< the worker arrangement's counters
  std::string worker_realtime;   ///< the worker thread's real-time settings ("off")
  double planned_advance_m = 0;  ///< how far the plan's mid-feet frame moved: the walk happened
  long late_starts = 0;          ///< paced: cycles that started after their period's start + one period
};

IdealCycleRun runIdealCycles(const model::RobotDescription& robot, const control::WalkingControllerOptions& options,
                             std::unique_ptr<qp::QpSolver> solver, const IdealCycleOptions& run_options);

}  // namespace telewalk::runtime
