#include "runtime/realtime.hpp"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace telewalk::runtime {

bool RealTimeReport::allApplied() const {
  for (const auto& i : items)
    if (!i.applied) return false;
  return !items.empty();
}

std::string RealTimeReport::summary() const {
  std::string s;
  for (const auto& i : items) {
    if (!s.empty()) s += "; ";
    s += i.setting + (i.applied ? " applied" : " refused (" + i.detail + ")");
  }
  return s.empty() ? "none requested" : s;
}

std::vector<int> currentAffinity() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

RealTimeReport applyRealTime(const RealTimeRequest& r) {
  RealTimeReport rep;
  if (r.cpu >= 0) {
    RealTimeReport::Item it{fmt::format("CPU {}", r.cpu), false, ""};
    if (r.cpu >= CPU_SETSIZE) {
      it.detail = "no such CPU";
    } else {
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(r.cpu, &one);
      const int e = pthread_setaffinity_np(pthread_self(), sizeof one, &one);
      it.applied = e == 0;
      if (e != 0) it.detail = std::strerror(e);
    }
    rep.items.push_back(it);
  }
  if (r.fifo) {
    RealTimeReport::Item it{fmt::format("SCHED_FIFO {}", r.fifo_priority), false, ""};
    if (r.fifo_priority < 1 || r.fifo_priority > 99) {
      it.detail = "priority outside 1..99";
    } else {
      sched_param p{};
      p.sched_priority = r.fifo_priority;
      const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
      it.applied = e == 0;
      if (e != 0) it.detail = std::strerror(e);
    }
    rep.items.push_back(it);
  }
  if (r.lock_memory) {
    RealTimeReport::Item it{"mlockall", false, ""};
    it.applied = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!it.applied) it.detail = std::strerror(errno);
    rep.items.push_back(it);
  }
  return rep;
}

void revertRealTime(const std::vector<int>& cpus) {
  sched_param p{};
  p.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
  if (!cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : cpus) CPU_SET(c, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  munlockall();
}

}  // namespace telewalk::runtime
