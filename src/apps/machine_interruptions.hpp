#pragma once
// How often the OS takes the CPU away from the calling thread, for the benchmarks' reports: a
// solve or a control cycle of d us is hit with a probability of about per_s * d, and a hit one takes
// about median_us longer. On this project's 2-core VM, idle: ~1400 per s of ~21 us (a 1 kHz
// interrupt), which alone sets the single-shot p99 of an 8 us QP solve.
#include <string>

namespace telewalk::io {
class JsonWriter;
}

namespace telewalk::apps {

struct MachineInterruptions {
  double seconds = 0;        ///< measured
  double threshold_us = 5;   ///< a gap between two clock reads longer than this is an interruption
  long count = 0;
  double per_s = 0, median_us = 0, p99_us = 0;
  double stolen_fraction = 0;  ///< of the measured time, spent in gaps
};

/// Spins on the clock for `duration_s` on the calling thread (pin it first to measure one CPU).
MachineInterruptions measureInterruptions(double duration_s, double threshold_us = 5.0);

/// One line: "1375 per s of 21 us median (p99 60 us), 3.4 % of the CPU; ...".
std::string describe(const MachineInterruptions& m);

/// The object "machine_interruptions": {measured_s, threshold_us, per_s, median_us, p99_us, stolen_fraction}.
void writeJson(io::JsonWriter& w, const MachineInterruptions& m);

}  // namespace telewalk::apps
