// The unicycle trajectory MPC (solvers/nlp/problem_families.hpp) in closed loop, for every NLP mode:
//   build/bin/bench_nlp --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// One benchmark iteration is one MPC tick: the plant moves by the first knot of the last solution plus
// a deterministic disturbance, the reference moves on a circle, the guess is the last solution (and
// its multipliers) shifted by one knot, and the solver solves. Arguments: mode, knots N (n = 5N + 3,
// m = 3N + 3), Hessian (1 exact, 0 Gauss-Newton; the SQP then at tolerance 1e-6, else its default
// 1e-9; Ipopt at its defaults). Modes: sqp (to convergence), sqp_rti (one SQP
// step per tick), ipopt (warm_start_init_point with the shifted multipliers), ipopt_cold (x only).
// Counters: iters = NLP iterations per tick, p50_us / p99_us of NlpResult::solve_time_s, usable =
// fraction of ticks with Solved (or RealTimeIteration for sqp_rti).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"

namespace {

using namespace telewalk::nlp;

enum Mode { kSqp = 0, kSqpRti = 1, kIpopt = 2, kIpoptCold = 3 };

std::unique_ptr<NlpSolver> makeSolver(Mode mode, bool exact) {
  // Gauss-Newton converges linearly: the SQP stops at 1e-6 there (its default 1e-9 is for Newton).
  SolverSettings sqp;
  if (!exact) sqp = {{"tolerance", 1e-6}, {"constraint_violation_tolerance", 1e-6}};
  SolverSettings rti = sqp;
  rti["real_time_iterations"] = std::int64_t{1};
  switch (mode) {
    case kSqp: return makeNlpSolver("sqp", sqp);
    case kSqpRti: return makeNlpSolver("sqp", rti);
    case kIpopt: return makeNlpSolver("ipopt");
    case kIpoptCold: return makeNlpSolver("ipopt", {{"warm_start", false}});
  }
  return nullptr;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_UnicycleMpc(benchmark::State& state) {
  const Mode mode = static_cast<Mode>(state.range(0));
  UnicycleMpcParameters p;
  p.knots = static_cast<int>(state.range(1));
  p.exact_hessian = state.range(2) != 0;
  UnicycleMpcProblem problem(p);
  auto solver = makeSolver(mode, p.exact_hessian);
  // Start from the converged solution of the first problem (as a running controller would be).
  auto first = makeSolver(kSqp, p.exact_hessian);
  const NlpResult& start = first->solve(problem, Eigen::VectorXd::Zero(problem.dimensions().variables));
  Eigen::VectorXd x = start.x, y_g = start.y_g, y_x = start.y_x;
  std::vector<double> times;
  times.reserve(1 << 16);
  long ticks = 0, iterations = 0, usable = 0;
  for (auto _ : state) {
    const double t = 0.1 * static_cast<double>(ticks);
    const int s1 = UnicycleMpcProblem::stateIndex(1);
    problem.setInitialState(x(s1) + 0.01 * std::sin(1.3 * t), x(s1 + 1) + 0.01 * std::cos(0.7 * t),
                            x(s1 + 2) + 0.02 * std::sin(t));
    problem.setReference(1.5 * std::cos(0.2 * t), 1.0 * std::sin(0.2 * t), 0.0);
    UnicycleMpcProblem::shiftOneKnot(x);
    UnicycleMpcProblem::shiftOneKnot(y_x);
    UnicycleMpcProblem::shiftMultipliersOneKnot(y_g);
    const NlpResult& r = solver->solve(problem, mode == kIpoptCold ? NlpInitialGuess{&x, nullptr, nullptr}
                                                                   : NlpInitialGuess{&x, &y_g, &y_x});
    benchmark::DoNotOptimize(r.x.data());
    if (times.size() < times.capacity()) times.push_back(r.solve_time_s);
    iterations += r.iterations;
    const bool ok = r.status == NlpStatus::Solved || (mode == kSqpRti && r.status == NlpStatus::RealTimeIteration);
    usable += ok ? 1 : 0;
    if (ok) {
      x = r.x;
      y_g = r.y_g;
      y_x = r.y_x;
    }
    ++ticks;
  }
  state.counters["iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, ticks));
  state.counters["usable"] = static_cast<double>(usable) / static_cast<double>(std::max(1L, ticks));
  state.counters["p50_us"] = 1e6 * percentile(times, 0.5);
  state.counters["p99_us"] = 1e6 * percentile(times, 0.99);
  state.counters["n"] = problem.dimensions().variables;
}

void modes(benchmark::internal::Benchmark* b) {
  for (int knots : {20, 50})
    for (int exact : {1, 0})
      for (int mode : {kSqp, kSqpRti, kIpopt, kIpoptCold}) b->Args({mode, knots, exact});
}

BENCHMARK(BM_UnicycleMpc)->Apply(modes)->ArgNames({"mode", "N", "exact"})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
