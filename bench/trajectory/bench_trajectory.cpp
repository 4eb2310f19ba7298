// Trajectory layer and simplified-model control timings: planner replanning, DCM trajectory
// generation and sampling, and one control cycle of each DCM controller (the MPC per QP backend).
// Per-iteration times: median = p50_us, tail = p99_us (see bench/support/sample_stats.hpp).
#include <benchmark/benchmark.h>

#include "control/dcm_mpc.hpp"
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "support/sample_stats.hpp"

#include <cmath>
#include <memory>
#include <string>

namespace {

using namespace telewalk;

control::WalkingLayersOptions shipped() {
  const auto file = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walking_layers.toml");
  return control::loadWalkingLayers(file.root());
}

/// A replan while walking: footsteps over the 5 s horizon + DCM plan from the next merge point.
void BM_PlannerReplan(benchmark::State& state) {
  const auto o = shipped();
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  walk.setCommand(trajectory::PlannerCommand::goal(1.0, 0.0), 0.0);
  walk.advance(2.0);
  std::vector<double> samples;
  samples.reserve(1 << 20);
  int k = 0;
  for (auto _ : state) {
    const double y = 0.1 * std::sin(0.1 * k++);  // the treadmill's goal changes every call
    bench::SampleTimer t(state, samples);
    benchmark::DoNotOptimize(walk.setCommand(trajectory::PlannerCommand::goal(0.8, y), 2.0));
  }
  bench::reportPercentiles(state, samples);
  state.counters["steps"] = static_cast<double>(walk.footstepsAt(1e9).steps.size());
}
BENCHMARK(BM_PlannerReplan)->UseManualTime()->MinTime(0.5);

/// DCM (+ ZMP, CoM) trajectory generation for a 5 s footstep plan.
void BM_DcmTrajectoryGeneration(benchmark::State& state) {
  const auto o = shipped();
  trajectory::UnicyclePlanner planner(o.trajectory.planner);
  trajectory::FootstepPlan plan;
  trajectory::PlannerStart start;
  start.left = {0, 0.08, 0};
  start.right = {0, -0.08, 0};
  planner.plan(start, trajectory::PlannerCommand::velocity(0.12, 0.1), plan);
  trajectory::DcmTrajectory dcm(o.trajectory.dcm);
  dcm.reserve(planner.maxSteps());
  std::vector<double> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    bench::SampleTimer t(state, samples);
    dcm.compute(plan, trajectory::DcmTrajectory::InitialState::atRest({0.015, 0.0}));
    benchmark::DoNotOptimize(dcm.numPieces());
  }
  bench::reportPercentiles(state, samples);
  state.counters["steps"] = static_cast<double>(plan.steps.size());
}
BENCHMARK(BM_DcmTrajectoryGeneration)->UseManualTime()->MinTime(0.5);

/// One cycle's references (DCM, ZMP, CoM, both feet, contacts).
void BM_ReferenceSample(benchmark::State& state) {
  const auto o = shipped();
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.12, 0.1), 0.0);
  trajectory::WalkingReference ref;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  int k = 0;
  for (auto _ : state) {
    const double t = 0.01 * (k++ % 500);
    bench::SampleTimer timer(state, samples);
    walk.evaluate(t, ref);
    benchmark::DoNotOptimize(ref);
  }
  bench::reportPercentiles(state, samples);
}
BENCHMARK(BM_ReferenceSample)->UseManualTime()->MinTime(0.5);

/// Closed loop on a LIPM plant, walking with a push every 1.7 s (so ZMP constraints become active);
/// only the controller's update is timed.
void runControllerCycle(benchmark::State& state, bool mpc, const std::string& backend) {
  auto o = shipped();
  const double dt = o.trajectory.control_period_s, w = o.trajectory.dcm.omega();
  o.control.mpc.solver = backend;
  std::unique_ptr<control::DcmTrackingController> ctrl;
  if (mpc)
    ctrl = std::make_unique<control::DcmMpc>(o.control.mpc, w, o.control.dcm, dt);
  else
    ctrl = std::make_unique<control::DcmController>(o.control.dcm, dt);
  trajectory::WalkingTrajectory walk(o.trajectory);
  trajectory::SupportPolygon feet;
  Eigen::Vector2d x, v;
  int k = 0;
  auto restart = [&] {
    walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
    const auto s = walk.dcmAt(0.0);
    x = s.com;
    v.setZero();
    ctrl->reset(s.zmp);
    walk.setCommand(trajectory::PlannerCommand::velocity(0.12, 0.1, 6.0), 0.0);
    k = 0;
  };
  restart();
  std::vector<double> samples;
  samples.reserve(1 << 20);
  int failures = 0;
  for (auto _ : state) {
    const double t = k * dt;
    if (t > 7.0) restart();
    if (k > 0 && k % 170 == 0) v += w * Eigen::Vector2d(0.02, -0.015);
    walk.advance(t);
    const Eigen::Vector2d dcm = x + v / w;
    const control::DcmControlOutput* u;
    {
      bench::SampleTimer timer(state, samples);
      u = &ctrl->update({t, dcm, &walk});
    }
    failures += u->solver_ok ? 0 : 1;
    walk.supportPolygonAt(t, o.trajectory.feet.sole, feet);
    const Eigen::Vector2d z = feet.project(u->zmp_W), e = x - z;
    const double c = std::cosh(w * dt), s = std::sinh(w * dt);
    x = z + e * c + v / w * s;
    v = e * w * s + v * c;
    ++k;
  }
  bench::reportPercentiles(state, samples);
  state.counters["qp_failures"] = failures;
  if (mpc) {
    state.counters["n"] = static_cast<double>(2 * o.control.mpc.horizon_samples);
    state.counters["m"] = static_cast<double>(8 * o.control.mpc.horizon_samples);
  }
}

void BM_DcmInstantaneousCycle(benchmark::State& state) { runControllerCycle(state, false, "active-set"); }
BENCHMARK(BM_DcmInstantaneousCycle)->UseManualTime()->MinTime(0.5);

void BM_DcmMpcCycle_ActiveSet(benchmark::State& state) { runControllerCycle(state, true, "active-set"); }
BENCHMARK(BM_DcmMpcCycle_ActiveSet)->UseManualTime()->Iterations(3000);
void BM_DcmMpcCycle_NloptSlsqp(benchmark::State& state) { runControllerCycle(state, true, "nlopt-slsqp"); }
BENCHMARK(BM_DcmMpcCycle_NloptSlsqp)->UseManualTime()->Iterations(150);
void BM_DcmMpcCycle_Ipopt(benchmark::State& state) { runControllerCycle(state, true, "ipopt"); }
BENCHMARK(BM_DcmMpcCycle_Ipopt)->UseManualTime()->Iterations(60);
void BM_DcmMpcCycle_Ceres(benchmark::State& state) { runControllerCycle(state, true, "ceres"); }
BENCHMARK(BM_DcmMpcCycle_Ceres)->UseManualTime()->Iterations(30);

}  // namespace

BENCHMARK_MAIN();
