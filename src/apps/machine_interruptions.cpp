#include "apps/machine_interruptions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "io/json_writer.hpp"

namespace telewalk::apps {

MachineInterruptions measureInterruptions(double duration_s, double threshold_us) {
  using Clock = std::chrono::steady_clock;
  MachineInterruptions m;
  m.threshold_us = threshold_us;
  std::vector<double> gaps;
  gaps.reserve(200000);  // more than 1 per 5 us over 1 s; beyond it gaps are counted in the stolen time only
  double stolen_us = 0;
  const auto t0 = Clock::now();
  auto prev = t0;
  for (;;) {
    const auto t = Clock::now();
    const double d = std::chrono::duration<double, std::micro>(t - prev).count();
    prev = t;
    if (d > threshold_us) {
      if (gaps.size() < gaps.capacity()) gaps.push_back(d);
      stolen_us += d;
    }
    if (std::chrono::duration<double>(t - t0).count() >= duration_s) break;
  }
  m.seconds = std::chrono::duration<double>(prev - t0).count();
  m.count = static_cast<long>(gaps.size());
  m.per_s = m.seconds > 0 ? static_cast<double>(m.count) / m.seconds : 0;
  if (!gaps.empty()) {
    std::sort(gaps.begin(), gaps.end());
    m.median_us = gaps[(gaps.size() - 1) / 2];
    m.p99_us = gaps[static_cast<std::size_t>(0.99 * static_cast<double>(gaps.size() - 1))];
  }
  m.stolen_fraction = m.seconds > 0 ? stolen_us * 1e-6 / m.seconds : 0;
  return m;
}

std::string describe(const MachineInterruptions& m) {
  return fmt::format("{:.0f} per s of {:.0f} us median (p99 {:.0f} us), {:.1f} % of the CPU (a gap > {:.0f} us between "
                     "two clock reads of a spinning thread, {:.1f} s measured)",
                     m.per_s, m.median_us, m.p99_us, 100.0 * m.stolen_fraction, m.threshold_us, m.seconds);
}

void writeJson(io::JsonWriter& w, const MachineInterruptions& m) {
  w.key("machine_interruptions");
  w.beginObject();
  w.field("measured_s", m.seconds);
  w.field("threshold_us", m.threshold_us);
  w.field("per_s", m.per_s);
  w.field("median_us", m.median_us);
  w.field("p99_us", m.p99_us);
  w.field("stolen_fraction", m.stolen_fraction);
  w.endObject();
}

}  // namespace telewalk::apps
