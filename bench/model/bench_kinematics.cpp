// One full kinematics update of the iCub model, as the controller does it each cycle: all frame
// poses, the Jacobians of l_sole, r_sole, l_hand, r_hand and chest, the CoM and its Jacobian; and the
// dynamics the torque layer adds (model/dynamics.hpp): the mass matrix (CRBA) and the bias forces
// (RNEA), each alone after forwardKinematics (the anchor: Pinocchio-class, a few us for 32 DoF).
#include <benchmark/benchmark.h>

#include <random>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "support/sample_stats.hpp"

namespace {

using namespace telewalk;

void BM_FullKinematicsUpdate(benchmark::State& state) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const model::RobotModel& m = robot.model;
  model::RobotData d(m);
  Eigen::MatrixXd J(6 * 5, m.nv()), Jc(3, m.nv());
  const int frames[] = {robot.frames.left_sole, robot.frames.right_sole, robot.frames.left_hand,
                        robot.frames.right_hand, robot.frames.torso};
  std::vector<Eigen::Isometry3d> poses(static_cast<std::size_t>(m.nFrames()));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::VectorXd s = robot.home_posture;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    s[0] = robot.home_posture[0] + u(rng);  // a new configuration each cycle
    {
      bench::SampleTimer t(state, samples);
      model::forwardKinematics(m, d, Eigen::Isometry3d::Identity(), s);
      for (int f = 0; f < m.nFrames(); ++f) poses[f] = model::framePose(m, d, f);
      for (int k = 0; k < 5; ++k) model::frameJacobian(m, d, frames[k], J.middleRows(6 * k, 6));
      model::comJacobian(m, d, Jc);
      benchmark::DoNotOptimize(poses.data());
      benchmark::DoNotOptimize(J.data());
      benchmark::DoNotOptimize(Jc.data());
    }
  }
  bench::reportPercentiles(state, samples);
  state.counters["frames"] = m.nFrames();
  state.counters["dof"] = m.nJoints();
}
BENCHMARK(BM_FullKinematicsUpdate)->UseManualTime()->MinTime(1.0);

// kind 0: the mass matrix; 1: the bias forces C nu + g.
void BM_Dynamics(benchmark::State& state) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const model::RobotModel& m = robot.model;
  model::RobotData d(m);
  model::DynamicsData dyn(m);
  Eigen::MatrixXd M(m.nv(), m.nv());
  Eigen::VectorXd h(m.nv());
  const Eigen::VectorXd nu = Eigen::VectorXd::Constant(m.nv(), 0.1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::VectorXd s = robot.home_posture;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    s[0] = robot.home_posture[0] + u(rng);
    model::forwardKinematics(m, d, Eigen::Isometry3d::Identity(), s);
    {
      bench::SampleTimer t(state, samples);
      if (state.range(0) == 0) model::massMatrix(m, d, dyn, M);
      else model::biasForces(m, d, dyn, nu, model::kStandardGravity, h);
      benchmark::DoNotOptimize(M.data());
      benchmark::DoNotOptimize(h.data());
    }
  }
  bench::reportPercentiles(state, samples);
  state.SetLabel(state.range(0) == 0 ? "mass matrix (CRBA)" : "bias forces (RNEA)");
  state.counters["nv"] = m.nv();
}
BENCHMARK(BM_Dynamics)->Arg(0)->Arg(1)->UseManualTime()->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
