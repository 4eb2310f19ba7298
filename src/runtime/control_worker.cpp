#include "runtime/control_worker.hpp"

#include <fmt/format.h>

namespace telewalk::runtime {

ControlWorker::ControlWorker(control::WalkingController& controller, const ControlWorkerOptions& options)
    : controller_(controller) {
  controller_.runOnWorker(&doorbell_, options.planning_lead_s);
  thread_ = std::thread([this, options] { run(options); });
  started_.wait(false, std::memory_order_acquire);
}

ControlWorker::~ControlWorker() {
  stop_.store(true, std::memory_order_release);
  doorbell_.fetch_add(1, std::memory_order_release);
  doorbell_.notify_one();
  thread_.join();
}

void ControlWorker::run(ControlWorkerOptions options) {
  if (options.apply_thread_settings) realtime_summary_ = applyRealTime(options.thread_settings).summary();
  started_.store(true, std::memory_order_release);
  started_.notify_one();
  std::uint32_t seen = doorbell_.load(std::memory_order_acquire);
  while (!stop_.load(std::memory_order_acquire)) {
    if (controller_.serveWorker()) {
      jobs_.fetch_add(1, std::memory_order_relaxed);
      continue;  // more may have arrived meanwhile
    }
    doorbell_.wait(seen, std::memory_order_acquire);  // returns at once if it rang since `seen`
    seen = doorbell_.load(std::memory_order_acquire);
  }
}

std::unique_ptr<ControlWorker> startControlWorker(bool on, ControlWorkerOptions options, bool realtime,
                                                  const std::vector<int>& cpus, control::WalkingController& controller) {
  if (!on) return nullptr;
  if (realtime) {
    options.apply_thread_settings = true;
    options.thread_settings.fifo = true;
    options.thread_settings.cpu = cpus.size() > 1 ? cpus[1] : (cpus.empty() ? -1 : cpus.front());
  }
  return std::make_unique<ControlWorker>(controller, options);
}

std::string describeWorker(const control::WorkerStats& s) {
  std::string out = fmt::format("plans {}/{} installed ({} stale, longest {:.0f} us)", s.plans_installed, s.plan_requests,
                                s.plans_stale, 1e6 * s.plan_compute_max_s);
  if (s.mpc.samples_posted > 0)
    out += fmt::format("; MPC {} of {} cycles from the worker, {} on the fallback, oldest {} cycles", s.mpc.solutions_used,
                       s.mpc.samples_posted, s.mpc.fallback_cycles, s.mpc.max_age_cycles);
  return out;
}

void writeWorkerJson(io::JsonWriter& w, const std::string& key, const control::WorkerStats& s, const std::string& settings) {
  w.key(key);
  w.beginObject();
  w.field("thread_settings", settings);
  w.field("plan_requests", s.plan_requests);
  w.field("plans_installed", s.plans_installed);
  w.field("plans_stale", s.plans_stale);
  w.field("plan_compute_max_us", 1e6 * s.plan_compute_max_s);
  w.field("mpc_samples", s.mpc.samples_posted);
  w.field("mpc_solutions_used", s.mpc.solutions_used);
  w.field("mpc_fallback_cycles", s.mpc.fallback_cycles);
  w.field("mpc_max_age_cycles", s.mpc.max_age_cycles);
  w.endObject();
}

}  // namespace telewalk::runtime
