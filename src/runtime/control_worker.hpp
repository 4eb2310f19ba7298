#pragma once
/// @file control_worker.hpp
/// The robot computer's second core: a thread that replans and solves the DCM MPC for a
/// WalkingController (WalkingController::runOnWorker), while the control loop runs step() on its own
/// thread and never waits for it. The worker sleeps on the controller's doorbell (a futex wait), so
/// it costs nothing between requests; it can be pinned and given SCHED_FIFO below the loop's priority.
#include <atomic>
#include <cstdint>
#include <string>
#include <memory>
#include <thread>
#include <vector>

#include "control/walking_controller.hpp"
#include "io/json_writer.hpp"
#include "runtime/realtime.hpp"

namespace telewalk::runtime {

struct ControlWorkerOptions {
  double planning_lead_s = 0.02;  ///< [runtime] planning_lead_s: merge points at least this far ahead
  /// Apply `thread_settings` on the worker thread (pinning, SCHED_FIFO), each reported.
  bool apply_thread_settings = false;
  RealTimeRequest thread_settings{true, 70, -1, false};  ///< FIFO below the loop's 80; no second mlockall
};

class ControlWorker {
 public:
  /// Switches `controller` to the worker arrangement and starts the thread. The controller must
  /// have been reset() and must outlive this object.
  ControlWorker(control::WalkingController& controller, const ControlWorkerOptions& options = {});
  ~ControlWorker();  ///< stops and joins the thread
  ControlWorker(const ControlWorker&) = delete;
  ControlWorker& operator=(const ControlWorker&) = delete;

  /// The worker thread's settings, as applied or refused ("off" when not requested).
  /// Valid after the thread started, which the constructor waits for.
  const std::string& realtimeSummary() const { return realtime_summary_; }
  /// Calls of serveWorker() that did work.
  long jobs() const { return jobs_.load(std::memory_order_relaxed); }

 private:
  void run(ControlWorkerOptions options);

  control::WalkingController& controller_;
  std::atomic<std::uint32_t> doorbell_{0};
  std::atomic<bool> stop_{false}, started_{false};
  std::atomic<long> jobs_{0};
  std::string realtime_summary_ = "off";
  std::thread thread_;
};

/// The runners' worker (`[runtime] worker_thread`): null when `on` is false. With `realtime` (the
/// loop pinned to the first of `cpus` at FIFO 80), the worker goes to the second at FIFO 70. `cpus`:
/// the CPUs the process may use, read before the loop's thread was pinned.
std::unique_ptr<ControlWorker> startControlWorker(bool on, ControlWorkerOptions options, bool realtime,
                                                  const std::vector<int>& cpus, control::WalkingController& controller);

/// "plans 5/5 installed (0 stale, longest 51 us); MPC 1499 of 1500 cycles from the worker, 1 on the
/// fallback, oldest 3 cycles".
std::string describeWorker(const control::WorkerStats& stats);
/// The same as a JSON object under `key`, with the thread's settings.
void writeWorkerJson(io::JsonWriter& w, const std::string& key, const control::WorkerStats& stats,
                     const std::string& settings);

}  // namespace telewalk::runtime
