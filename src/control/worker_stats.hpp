#pragma once
/// @file worker_stats.hpp
/// Counters of the two-thread arrangement (WalkingController::runOnWorker), in a header of their own
/// so that summaries can carry them without the controller's headers.

namespace telewalk::control {

/// Counters of the worker-thread arrangement (all zero when the MPC runs in the loop).
struct MpcWorkerStats {
  long samples_posted = 0;     ///< samples handed to the worker
  long solutions_used = 0;     ///< cycles that applied a worker solution
  long fallback_cycles = 0;    ///< cycles on the instantaneous law: no solution yet, failed or too old
  long max_age_cycles = 0;     ///< the oldest solution applied, in control cycles after its sample
};

/// The counters of the two-thread arrangement (runOnWorker): replanning and the DCM MPC on a worker.
struct WorkerStats {
  bool on_worker = false;
  long plan_requests = 0;   ///< requests handed to the worker
  long plans_installed = 0; ///< computed plans that took over at their merge point
  long plans_stale = 0;     ///< computed too late (their merge point passed) or for a replaced plan: asked again
  double plan_compute_max_s = 0;  ///< the worker's longest replanning
  MpcWorkerStats mpc;       ///< zeros without the MPC
};

}  // namespace telewalk::control
