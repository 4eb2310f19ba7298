// The DCM MPC gives the same answer with every registered QP backend (to each backend's tolerance).
// Snapshots: walking, after a push that makes ZMP constraints active, in single and double support.
#include "control/dcm_mpc.hpp"
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace telewalk::control {
namespace {

struct Snapshot {
  double t;
  Eigen::Vector2d dcm_offset;
};

TEST(DcmMpcBackends, SameSolutionAsTheActiveSetSolver) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  const WalkingLayersOptions o = loadWalkingLayers(file.root());
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.1, 4.0), 0.0);
  walk.advance(0.01);
  const Snapshot snaps[] = {{1.3, {0.0, 0.0}}, {1.6, {0.03, 0.01}}, {2.0, {0.045, -0.02}}, {2.45, {-0.03, 0.04}}};
  const double w = o.trajectory.dcm.omega();

  DcmMpc::Options ref_opts = o.control.mpc;
  ref_opts.solver = "active-set";
  int compared = 0;
  for (const std::string& name : qp::registeredSolvers()) {
    if (name == "active-set") continue;
    DcmMpc::Options opts = o.control.mpc;
    opts.solver = name;
    // Every backend, Ceres included (a penalty method that once did not reach the tolerances here,
    // and solves this QP since: issue 29), must say Solved on every snapshot and agree.
    std::unique_ptr<DcmMpc> mpc;
    try {
      mpc = std::make_unique<DcmMpc>(opts, w, o.control.dcm, o.trajectory.control_period_s);
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << " cannot be built: " << e.what();
      continue;
    }
    DcmMpc ref(ref_opts, w, o.control.dcm, o.trajectory.control_period_s);
    double worst_x = 0.0, worst_u0 = 0.0;
    int active = 0;
    for (const Snapshot& s : snaps) {
      const Eigen::Vector2d dcm = walk.dcmAt(s.t).dcm + s.dcm_offset;
      ref.reset(walk.dcmAt(s.t).zmp);
      mpc->reset(walk.dcmAt(s.t).zmp);
      const DcmControlOutput a = ref.update({s.t, dcm, &walk});
      const DcmControlOutput b = mpc->update({s.t, dcm, &walk});
      std::printf("  %s t=%.2f status %s, %d iterations, %.0f us\n", name.c_str(), s.t,
                  std::string(qp::toString(mpc->lastResult().status)).c_str(), mpc->lastResult().iterations,
                  1e6 * mpc->lastResult().solve_time_s);
      ASSERT_TRUE(a.solver_ok);
      EXPECT_TRUE(b.solver_ok) << name << " at t = " << s.t << ": " << mpc->lastResult().message
                               << " (primal residual " << mpc->lastResult().residuals.primal << ", dual "
                               << mpc->lastResult().residuals.dual << ", " << mpc->lastResult().iterations
                               << " iterations)";
      const Eigen::VectorXd& xa = ref.lastResult().x;
      const Eigen::VectorXd& xb = mpc->lastResult().x;
      worst_x = std::max(worst_x, (xa - xb).lpNorm<Eigen::Infinity>());
      worst_u0 = std::max(worst_u0, (a.zmp_W - b.zmp_W).lpNorm<Eigen::Infinity>());
      for (int i = 0; i < ref.problem().numConstraints(); ++i)
        active += ref.lastResult().y_A[i] > 1e-9 ? 1 : 0;
    }
    std::printf("dcm_mpc backend %-12s max |x - x_active_set| %.3e m, max |u0 diff| %.3e m\n", name.c_str(), worst_x,
                worst_u0);
    EXPECT_GT(active, 0) << "the snapshots must exercise active ZMP constraints";
    ++compared;
    // 0.1 mm on the ZMP: far below what a foot can resolve, and above each backend's stopping tolerance.
    EXPECT_LT(worst_x, 1e-4) << name;
  }
  EXPECT_EQ(compared, 3) << "ipopt, nlopt-slsqp and ceres each compared on every snapshot";
}

}  // namespace
}  // namespace telewalk::control
