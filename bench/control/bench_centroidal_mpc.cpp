// The centroidal MPC's NLP (control/reduced/centroidal_mpc_problem.hpp) in closed loop on a scripted
// walk, for each NLP mode:
//   build/bin/bench_centroidal_mpc --benchmark_min_time=1
// One iteration is one MPC tick of dT = 0.1 s: the plant is the last solution's knot 1 plus a small
// deterministic disturbance, the schedule and references move on by one knot (a 0.8 s step: 0.5 s
// single support, 0.3 s double support, 0.2 m steps at 0.25 m/s; the next two footsteps adjustable),
// the guess is the last solution and multipliers shifted one knot (slots moved down when a step
// lands), and the solver solves. Arguments: mode (0 sqp to convergence, 1 sqp with one real-time
// iteration, 2 ipopt warm-started with the shifted multipliers), knots N. Counters: iters per tick,
// p50_us / p99_us of NlpResult::solve_time_s, usable = fraction of ticks Solved (or
// RealTimeIteration for RTI), n, m.
// TELEWALK_RECORD_NLP_DIR=DIR writes every tick's NLP of the sqp mode as a record (family
// "centroidal_mpc") that `telewalk bench nlp --problems DIR` replays through every backend.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "control/reduced/centroidal_mpc_problem.hpp"
#include "solvers/nlp/nlp_recording.hpp"
#include "solvers/nlp/nlp_solver.hpp"

namespace {

using namespace telewalk;
using control::CentroidalFootstep;
using control::CentroidalMpcInput;
using control::CentroidalMpcProblem;

constexpr double kStepPeriod_s = 0.8, kSingleSupport_s = 0.5, kStepLength_m = 0.2, kHalfWidth_m = 0.07;
constexpr double kComHeight_m = 0.53, kSoleMiddle_m = 0.0315;
constexpr double kStart_s = 0.6;  // double support before the first step

// Footstep g of the walk: 0 left and 1 right at x = 0; g >= 2 lands at the end of the single support
// of step period g - 2 (periods start at kStart_s), at x = (g - 1) L, on foot g % 2.
Eigen::Vector3d nominalFootstep(int g) {
  return {g < 2 ? 0.0 : kStepLength_m * (g - 1), g % 2 == 0 ? kHalfWidth_m : -kHalfWidth_m, 0.0};
}
double landingTime(int g) { return g < 2 ? -1.0 : kStart_s + kStepPeriod_s * (g - 2) + kSingleSupport_s; }

// The footstep each foot stands on at time t (-1: swing).
std::array<int, 2> feetAt(double t_s) {
  if (t_s < kStart_s - 1e-9) return {0, 1};
  const double t = t_s - kStart_s;
  const int i = static_cast<int>(std::floor(t / kStepPeriod_s + 1e-9));
  const double phase = t - i * kStepPeriod_s;
  std::array<int, 2> on{};
  const int swing = i + 2;
  on[static_cast<std::size_t>(swing % 2)] = phase < kSingleSupport_s - 1e-9 ? -1 : swing;
  on[static_cast<std::size_t>((i + 1) % 2)] = i + 1;
  return on;
}

struct Walk {
  std::vector<Eigen::Vector3d> landed;  // by footstep g: where it was put (the adjusted position)
  int first_footstep = 0;               // g of the input's footstep 0
  int first_adjustable = -1;            // g of slot 0 (-1: none)
};

// The input at time t_s: the footsteps the horizon touches (those not landed yet adjustable, two at
// most), the CoM reference moving at the walk's mean speed over the middle of the soles.
void fillInput(Walk& walk, double t_s, double dt, int N, CentroidalMpcInput& in) {
  int lo = 1 << 30, hi = -1;
  for (int k = 0; k < N; ++k)
    for (int g : feetAt(t_s + k * dt))
      if (g >= 0) lo = std::min(lo, g), hi = std::max(hi, g);
  in.footsteps.resize(static_cast<std::size_t>(hi - lo + 1));
  walk.first_footstep = lo;
  walk.first_adjustable = -1;
  int slots = 0;
  for (int g = lo; g <= hi; ++g) {
    CentroidalFootstep& f = in.footsteps[static_cast<std::size_t>(g - lo)];
    f.foot = g % 2 == 0 ? control::Foot::Left : control::Foot::Right;
    const bool landed = landingTime(g) <= t_s + 1e-9;
    f.position_W = landed && g < static_cast<int>(walk.landed.size()) ? walk.landed[static_cast<std::size_t>(g)] : nominalFootstep(g);
    f.yaw_rad = 0.0;
    f.adjustable = !landed && slots < 2;
    if (f.adjustable && slots++ == 0) walk.first_adjustable = g;
  }
  for (int k = 0; k < N; ++k) {
    const std::array<int, 2> on = feetAt(t_s + k * dt);
    for (int foot = 0; foot < 2; ++foot)
      in.contact[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)] =
          on[static_cast<std::size_t>(foot)] < 0 ? -1 : on[static_cast<std::size_t>(foot)] - lo;
  }
  const double speed = kStepLength_m / kStepPeriod_s;
  for (int k = 0; k <= N; ++k) {
    const double t = t_s + k * dt;
    in.com_reference_W[static_cast<std::size_t>(k)] = {kSoleMiddle_m + speed * std::max(0.0, t - kStart_s), 0.0, kComHeight_m};
    in.com_velocity_reference_W[static_cast<std::size_t>(k)] = {t > kStart_s ? speed : 0.0, 0.0, 0.0};
  }
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_CentroidalMpc(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  control::CentroidalMpcOptions o;
  o.horizon_knots = static_cast<int>(state.range(1));
  const control::CentroidalModel model = control::CentroidalModel::fromSoleRectangles(
      33.0, 0.5, {-0.068, 0.131}, {-0.045, 0.053}, {-0.068, 0.131}, {-0.053, 0.045});
  CentroidalMpcProblem problem(o, model);
  const double dt = o.knot_interval_s;
  const int N = o.horizon_knots;
  Walk walk;
  CentroidalMpcInput in;
  in.resize(N);
  in.footsteps.reserve(static_cast<std::size_t>(2 * N + 4));
  in.com_W = {kSoleMiddle_m, 0.0, kComHeight_m};
  fillInput(walk, 0.0, dt, N, in);
  if (!problem.setInput(in).empty()) state.SkipWithError("input refused");
  nlp::SolverSettings rti{{"real_time_iterations", std::int64_t{1}}};
  auto solver = mode == 0 ? nlp::makeNlpSolver("sqp") : mode == 1 ? nlp::makeNlpSolver("sqp", rti) : nlp::makeNlpSolver("ipopt");
  auto first = nlp::makeNlpSolver("sqp");
  Eigen::VectorXd x;
  problem.initialGuess(x);
  const nlp::NlpResult& start = first->solve(problem, {&x, nullptr, nullptr});
  if (!start.isSolutionUsable()) state.SkipWithError(("first solve: " + start.message).c_str());
  x = start.x;
  Eigen::VectorXd y_g = start.y_g, y_x = start.y_x;
  const char* record_dir = mode == 0 ? std::getenv("TELEWALK_RECORD_NLP_DIR") : nullptr;
  std::vector<double> times;
  times.reserve(1 << 14);
  long ticks = 0, iterations = 0, usable = 0, failures = 0;
  control::CentroidalMpcSolution out;
  double t_s = 0.0;
  for (auto _ : state) {
    // The plant: the solution's knot 1, disturbed; the walk repeats after 8 s.
    const int s1 = CentroidalMpcProblem::stateIndex(1);
    in.com_W = x.segment<3>(s1) + Eigen::Vector3d(0.002 * std::sin(1.3 * t_s), 0.002 * std::cos(0.7 * t_s), 0.0);
    in.com_velocity_W = x.segment<3>(s1 + 3) + Eigen::Vector3d(0.01 * std::sin(2.1 * t_s), 0.0, 0.0);
    in.angular_momentum_W = x.segment<3>(s1 + 6);
    problem.extractSolution(x, out);
    for (int j = 0; j < static_cast<int>(out.footstep_position_W.size()); ++j) {
      const int g = walk.first_footstep + j;
      while (g >= static_cast<int>(walk.landed.size())) walk.landed.push_back(nominalFootstep(static_cast<int>(walk.landed.size())));
      if (landingTime(g) > t_s) walk.landed[static_cast<std::size_t>(g)] = out.footstep_position_W[static_cast<std::size_t>(j)];
    }
    const int adjustable_before = walk.first_adjustable;
    t_s += dt;
    fillInput(walk, t_s, dt, N, in);
    const int landed = adjustable_before >= 0 && walk.first_adjustable >= 0 ? walk.first_adjustable - adjustable_before : 0;
    if (!problem.setInput(in).empty()) {
      state.SkipWithError("input refused");
      break;
    }
    problem.shiftOneKnot(x, landed);
    problem.shiftBoundMultipliers(y_x, landed);
    problem.shiftConstraintMultipliers(y_g);
    if (record_dir != nullptr) {
      nlp::NlpRecord rec;
      rec.family = "centroidal_mpc";
      rec.parameters = problem.toParameters();
      rec.x0 = x;
      rec.y_g0 = y_g;
      rec.y_x0 = y_x;
      rec.seq = ticks;
      rec.time_s = t_s;
      nlp::writeNlpRecord(record_dir, rec);
    }
    const nlp::NlpResult& r = solver->solve(problem, {&x, &y_g, &y_x});
    benchmark::DoNotOptimize(r.x.data());
    if (times.size() < times.capacity()) times.push_back(r.solve_time_s);
    iterations += r.iterations;
    const bool ok = r.status == nlp::NlpStatus::Solved || (mode == 1 && r.status == nlp::NlpStatus::RealTimeIteration);
    usable += ok ? 1 : 0;
    if (!ok && ++failures <= 3)  // the first few reasons, for whoever reads the run
      std::fprintf(stderr, "mode %d tick %ld (t %.1f s): %s\n", mode, ticks, t_s, r.message.c_str());
    if (ok) {
      x = r.x;
      y_g = r.y_g;
      y_x = r.y_x;
    }
    ++ticks;
    if (t_s > 8.0) {  // start the walk again from its first solution
      t_s = 0.0;
      walk = Walk{};
      in.com_W = {kSoleMiddle_m, 0.0, kComHeight_m};
      in.com_velocity_W.setZero();
      in.angular_momentum_W.setZero();
      fillInput(walk, 0.0, dt, N, in);
      (void)problem.setInput(in);
      x = start.x;
      y_g = start.y_g;
      y_x = start.y_x;
    }
  }
  state.counters["iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, ticks));
  state.counters["usable"] = static_cast<double>(usable) / static_cast<double>(std::max(1L, ticks));
  state.counters["p50_us"] = 1e6 * percentile(times, 0.5);
  state.counters["p99_us"] = 1e6 * percentile(times, 0.99);
  state.counters["n"] = problem.dimensions().variables;
  state.counters["m"] = problem.dimensions().constraints;
}

BENCHMARK(BM_CentroidalMpc)
    ->ArgsProduct({{0, 1, 2}, {15}})
    ->ArgNames({"mode", "N"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
