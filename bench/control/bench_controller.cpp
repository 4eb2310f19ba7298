// The whole controller cycle (legged odometry, trajectory layer, DCM + ZMP-CoM control, whole-body QP)
// per QP backend, without the simulator: the robot is control::IdealRobot (perfect position tracking),
// and it walks forward (a new goal every 3 s) so the cycles include single and double support.
#include <benchmark/benchmark.h>

#include "control/ideal_robot.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"
#include "support/sample_stats.hpp"

namespace {

using namespace telewalk;

void BM_ControllerCycle(benchmark::State& state, const char* solver) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
  control::WalkingController ctl(robot, options, qp::makeSolver(solver));
  control::IdealRobot ideal(robot, options.layers.trajectory.control_period_s);
  ctl.reset(ideal.measurement());
  Eigen::VectorXd q_ref(robot.model.nJoints());
  std::vector<double> samples;
  samples.reserve(1 << 18);
  long k = 0, failures = 0;
  for (auto _ : state) {
    if (k % 300 == 50) {
      state.PauseTiming();
      ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), ideal.measurement().time_s);
      state.ResumeTiming();
    }
    {
      bench::SampleTimer timer(state, samples);
      failures += ctl.step(ideal.measurement(), q_ref) ? 0 : 1;
    }
    ideal.apply(q_ref, ctl.telemetry().feet_contact);
    ++k;
  }
  bench::reportPercentiles(state, samples);
  state.counters["qp_failures"] = static_cast<double>(failures);
}
BENCHMARK_CAPTURE(BM_ControllerCycle, active_set, "active-set")->UseManualTime()->Iterations(3000);
BENCHMARK_CAPTURE(BM_ControllerCycle, ipopt, "ipopt")->UseManualTime()->Iterations(1000);
BENCHMARK_CAPTURE(BM_ControllerCycle, nlopt_slsqp, "nlopt-slsqp")->UseManualTime()->Iterations(1000);
BENCHMARK_CAPTURE(BM_ControllerCycle, ceres, "ceres")->UseManualTime()->Iterations(1000);

}  // namespace

BENCHMARK_MAIN();
