#pragma once
// Real-time settings for the thread that runs the control loop, as the robot's computer would use them:
// SCHED_FIFO at a priority, pinned to one CPU, and the process's memory locked (no page faults in the
// loop). Each is tried and reported as applied or refused with the reason (a container or a user
// without CAP_SYS_NICE / RLIMIT_MEMLOCK is refused; the loop then runs without it).
#include <string>
#include <vector>

namespace telewalk::runtime {

struct RealTimeRequest {
  bool fifo = true;        ///< SCHED_FIFO for the calling thread
  int fifo_priority = 80;  ///< 1..99
  int cpu = 0;             ///< pin the calling thread to this CPU (-1: leave the affinity alone)
  bool lock_memory = true; ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RealTimeReport {
  struct Item {
    std::string setting;  ///< "SCHED_FIFO 80", "CPU 0", "mlockall"
    bool applied = false;
    std::string detail;   ///< the error when refused
  };
  std::vector<Item> items;
  bool allApplied() const;
  /// "SCHED_FIFO 80 applied; CPU 0 applied; mlockall refused (Operation not permitted)".
  std::string summary() const;
};

/// Applies `request` to the calling thread (and mlockall to the process). Never throws; an invalid
/// request (priority outside 1..99, a CPU this process may not use) is reported as refused.
RealTimeReport applyRealTime(const RealTimeRequest& request);

/// Undoes applyRealTime for the calling thread: SCHED_OTHER, the affinity it had before (`cpus`, from
/// currentAffinity()), munlockall.
void revertRealTime(const std::vector<int>& cpus);
/// The CPUs the calling thread may run on.
std::vector<int> currentAffinity();

/// Applies the request on construction when `on` (report in summary()), undoes it on destruction.
class ScopedRealTime {
 public:
  ScopedRealTime(bool on, const RealTimeRequest& request = {}) : on_(on), cpus_(currentAffinity()) {
    if (on_) summary_ = applyRealTime(request).summary();
  }
  ~ScopedRealTime() {
    if (on_) revertRealTime(cpus_);
  }
  ScopedRealTime(const ScopedRealTime&) = delete;
  ScopedRealTime& operator=(const ScopedRealTime&) = delete;
  /// Empty when not requested.
  const std::string& summary() const { return summary_; }

 private:
  bool on_;
  std::vector<int> cpus_;
  std::string summary_;
};

}  // namespace telewalk::runtime
