// The whole controller cycle (legged odometry, trajectory layer, DCM + ZMP-CoM control, whole-body QP)
// per QP backend, without the simulator: the robot is replaced by perfect position tracking, and the
// robot walks forward (a new goal every 3 s) so the cycles include single and double support.
#include <benchmark/benchmark.h>

#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"
#include "support/sample_stats.hpp"

namespace {

using namespace telewalk;

void BM_ControllerCycle(benchmark::State& state, const char* solver) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = control::WalkingControllerOptions::fromConfig(cfg.root());
  control::WalkingController ctl(robot, options, qp::makeSolver(solver));
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  m.left_foot_wrench << 0, 0, robot.model.totalMass() * 9.81 / 2, 0, 0, 0;
  m.right_foot_wrench = m.left_foot_wrench;
  ctl.reset(m);
  Eigen::VectorXd q_ref(robot.model.nJoints());
  const double dt = options.layers.trajectory.control_period_s;
  std::vector<double> samples;
  samples.reserve(1 << 18);
  long k = 0, failures = 0;
  for (auto _ : state) {
    if (k % 300 == 50) {
      state.PauseTiming();
      ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), m.time_s);
      state.ResumeTiming();
    }
    {
      bench::SampleTimer timer(state, samples);
      failures += ctl.step(m, q_ref) ? 0 : 1;
    }
    m.time_s += dt;
    m.joint_velocities = (q_ref - m.joint_positions) / dt;
    m.joint_positions = q_ref;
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
