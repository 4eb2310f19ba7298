#pragma once
// Per-iteration timing for Google Benchmark: each iteration is timed on its own (steady_clock,
// manual time) so that the run reports the distribution's median and tail, not only the mean.
//   for (auto _ : state) { SampleTimer t(samples); work(); }   then  reportPercentiles(state, samples);
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace telewalk::bench {

class SampleTimer {
 public:
  SampleTimer(benchmark::State& state, std::vector<double>& samples)
      : state_(state), samples_(samples), t0_(std::chrono::steady_clock::now()) {}
  ~SampleTimer() {
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    state_.SetIterationTime(dt);
    samples_.push_back(dt);
  }

 private:
  benchmark::State& state_;
  std::vector<double>& samples_;
  std::chrono::steady_clock::time_point t0_;
};

/// Adds p50, p90, p99 and max counters, in microseconds.
inline void reportPercentiles(benchmark::State& state, std::vector<double>& samples) {
  if (samples.empty()) return;
  std::sort(samples.begin(), samples.end());
  auto at = [&](double q) { return 1e6 * samples[static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1))]; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p90_us"] = at(0.9);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = 1e6 * samples.back();
}

}  // namespace telewalk::bench
