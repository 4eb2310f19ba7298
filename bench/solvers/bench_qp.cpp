// Whole-body-QP-shaped benchmarks for every backend.
//   build/bin/bench_qp --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Problems: n = 29 or 35 variables (6 free base + joints with box bounds), 15 equalities, PD H =
// J'WJ + 1e-3 I from a random full-rank J; a precomputed drifting sequence of 200 problems walked
// forth and back so consecutive solves are neighbours (the active set changes by a few
// constraints; counter iters = added + dropped constraints per solve for active-set).
//   warm_driftH: H, A, g, b all drift (whole-body QP: H changes every tick);
//   warm_fixedH: H and A fixed, g and b drift (MPC-like);  cold: resetWarmStart() before each solve.
// Counters p50_us / p90_us / p99_us are percentiles of QpResult::solve_time_s (the full solve():
// validation, backend, residual check).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "solvers/registry.hpp"
#include "tests/solvers/qp_generators.hpp"

namespace {

using namespace telewalk::qp;

enum Mode { kWarmDriftH = 0, kWarmFixedH = 1, kCold = 2 };
const char* kBackends[] = {"active-set", "ipopt", "nlopt-slsqp", "ceres"};

std::vector<QpProblem> makeSequence(int n, bool drift_hessian) {
  std::mt19937 rng(12345);
  testing::WholeBodySequence seq(rng, n, 15, drift_hessian);
  seq.drift = 0.3;
  seq.target_scale = 3.0;  // ~9 active bounds, ~2 added/dropped constraints per warm solve
  std::vector<QpProblem> problems;
  for (int k = 0; k < 200; ++k) {
    seq.step(k);
    problems.push_back(seq.problem);
  }
  return problems;
}

void BM_Qp(benchmark::State& state) {
  const char* backend = kBackends[state.range(0)];
  const int n = static_cast<int>(state.range(1));
  const Mode mode = static_cast<Mode>(state.range(2));
  const std::vector<QpProblem> problems = makeSequence(n, mode != kWarmFixedH);
  auto solver = makeSolver(backend);
  solver->reserve(n, 15);
  solver->solve(problems[0]);
  std::vector<double> times;
  times.reserve(1 << 16);
  std::size_t k = 0;
  int dir = 1;
  long iterations = 0;
  long solved = 0;
  for (auto _ : state) {
    if (mode == kCold) solver->resetWarmStart();
    const QpResult& r = solver->solve(problems[k]);
    benchmark::DoNotOptimize(r.x.data());
    if (times.size() < times.capacity()) times.push_back(r.solve_time_s);
    iterations += r.iterations;
    solved += r.status == QpStatus::Solved ? 1 : 0;
    if ((dir > 0 && k + 1 == problems.size()) || (dir < 0 && k == 0)) dir = -dir;
    k = static_cast<std::size_t>(static_cast<long>(k) + dir);
  }
  std::sort(times.begin(), times.end());
  auto pct = [&](double p) { return times.empty() ? 0.0 : 1e6 * times[static_cast<std::size_t>(p * (times.size() - 1))]; };
  state.counters["p50_us"] = pct(0.5);
  state.counters["p90_us"] = pct(0.9);
  state.counters["p99_us"] = pct(0.99);
  state.counters["iters"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
  state.counters["solved_frac"] = static_cast<double>(solved) / static_cast<double>(state.iterations());
  static const char* kModes[] = {"warm_driftH", "warm_fixedH", "cold"};
  state.SetLabel(std::string(backend) + " n=" + std::to_string(n) + " " + kModes[mode]);
}

void args(benchmark::internal::Benchmark* b) {
  for (int backend = 0; backend < 4; ++backend)
    for (int n : {29, 35})
      for (int mode : {kWarmDriftH, kWarmFixedH, kCold}) b->Args({backend, n, mode});
}

BENCHMARK(BM_Qp)->Apply(args)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
