// The DCM MPC with its QP on a worker (issue 16): the loop hands a sample over each cycle and applies
// the newest solution; without one it uses the saturated instantaneous law. Driven here on one thread
// (serveWorker() called by the test between cycles, and sometimes not), so the outcome is exact:
// a LIPM walk tracks as well as with the MPC in the loop, and every fallback is counted.
#include "control/dcm_mpc.hpp"
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "lipm_plant.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

namespace telewalk::control {
namespace {

struct LipmRun {
  double max_dcm_error = 0;
  double max_zmp_violation = -1;
  MpcWorkerStats stats;
  std::uint32_t doorbell = 0;
};

// `serve_every`: the worker solves after every k-th cycle (0: the MPC in the loop).
LipmRun walkLipm(int serve_every) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  const WalkingLayersOptions o = loadWalkingLayers(file.root());
  const double dt = o.trajectory.control_period_s;
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  DcmMpc mpc(o.control.mpc, o.trajectory.dcm.omega(), o.control.dcm, dt);
  std::atomic<std::uint32_t> doorbell{0};
  if (serve_every > 0) mpc.runOnWorker(&doorbell);
  testing::LipmPlant lipm;
  lipm.omega = o.trajectory.dcm.omega();
  trajectory::WalkingReference ref;
  walk.evaluate(0.0, ref);
  lipm.x = lipm.zmp = ref.dcm.com;
  mpc.reset(lipm.zmp);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.0, 3.0), 0.0);
  trajectory::SupportPolygon feet;
  LipmRun run;
  for (int k = 0; k <= static_cast<int>(std::lround(6.0 / dt)); ++k) {
    const double t = k * dt;
    walk.advance(t);
    walk.evaluate(t, ref);
    const Eigen::Vector2d dcm = lipm.x + lipm.v / lipm.omega;
    const DcmControlOutput& u = mpc.update({t, dcm, &walk});
    if (serve_every > 0 && k % serve_every == 0) mpc.serveWorker();
    walk.supportPolygonAt(t, o.trajectory.feet.sole, feet);
    run.max_zmp_violation = std::max(run.max_zmp_violation, feet.violation(u.zmp_W));
    if (t > 0.5) run.max_dcm_error = std::max(run.max_dcm_error, (dcm - ref.dcm.dcm).norm());
    lipm.step(u.zmp_W, feet, dt);
  }
  run.stats = mpc.workerStats();
  run.doorbell = doorbell.load();
  return run;
}

TEST(DcmMpcWorker, TracksAsInTheLoopWithOneCycleOfDelay) {
  const LipmRun loop = walkLipm(0);
  const LipmRun worker = walkLipm(1);
  std::printf("max DCM error: loop %.4f m, worker %.4f m\n", loop.max_dcm_error, worker.max_dcm_error);
  EXPECT_EQ(loop.stats.samples_posted, 0) << "in the loop nothing is handed over";
  EXPECT_EQ(worker.stats.samples_posted, 601);
  EXPECT_EQ(worker.doorbell, 601u) << "each sample rings the worker";
  EXPECT_EQ(worker.stats.fallback_cycles, 1) << "only the first cycle, before any solution";
  EXPECT_EQ(worker.stats.solutions_used, 600);
  EXPECT_EQ(worker.stats.max_age_cycles, 1);
  EXPECT_LT(worker.max_zmp_violation, 1e-6) << "the ZMP stays in the feet";
  EXPECT_LT(worker.max_dcm_error, 0.01);
  EXPECT_LT(worker.max_dcm_error, 2 * loop.max_dcm_error + 0.002);
}

TEST(DcmMpcWorker, ASlowWorkerIsBridgedByTheHorizonThenTheFallback) {
  // Solved every 3rd cycle: the loop applies u_k of an older solution (ages up to 3 cycles).
  const LipmRun slow = walkLipm(3);
  EXPECT_EQ(slow.stats.fallback_cycles, 1);
  EXPECT_EQ(slow.stats.max_age_cycles, 3);
  EXPECT_LT(slow.max_dcm_error, 0.02);
  EXPECT_LT(slow.max_zmp_violation, 1e-6);
  // A worker that answers once (cycle 0) and then never: its solution bridges the 1 s horizon
  // (cycles 1-99), then the instantaneous law every cycle, and the walk still goes on.
  const LipmRun silent = walkLipm(1000000);
  EXPECT_EQ(silent.stats.solutions_used, 99);
  EXPECT_EQ(silent.stats.max_age_cycles, 99);
  EXPECT_EQ(silent.stats.fallback_cycles, 601 - 99);
  EXPECT_LT(silent.max_zmp_violation, 1e-6);
}

}  // namespace
}  // namespace telewalk::control
