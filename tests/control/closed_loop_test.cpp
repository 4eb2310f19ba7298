// Closed loop on a LIPM plant: pushes (DCM jumps) and CoM-height errors, for both DCM controllers.
#include "control/dcm_controller.hpp"
#include "control/dcm_mpc.hpp"
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "lipm_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

namespace telewalk::control {
namespace {

using trajectory::PlannerCommand;
using trajectory::SupportPolygon;
using trajectory::WalkingTrajectory;

struct ConfigSet {
  io::ConfigFile file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  WalkingTrajectory::Options traj = WalkingTrajectory::Options::fromConfig(file.root());
  SimplifiedModelController::Options ctrl = SimplifiedModelController::Options::fromConfig(file.root(), traj.dcm.omega());
};

struct Scenario {
  bool mpc = false;
  double height_ratio = 1.0;       ///< true CoM height / model CoM height
  Eigen::Vector2d push{0.03, 0.0}; ///< DCM jump, m
  double t_push = 2.4;             ///< mid single support of the second step
  double period = 0.01;
  bool walking = true;             ///< false: standing in double support
};

struct Stats {
  double error_after = 0.0;       ///< max DCM error over [t_push + 1, t_push + 2]
  double max_error = 0.0;
  double feet_violation = -1.0;   ///< max violation of the real sole polygon by the commanded ZMP
  double box_violation = -1.0;    ///< max violation of the ZMP box by the commanded ZMP
  double demanded_box_violation = -1.0;  ///< same for the law before saturation
  int saturated_cycles = 0;
  int solver_failures = 0;
  double max_solve_s = 0.0, sum_solve_s = 0.0;
  int solves = 0;
};

Stats run(const Scenario& sc) {
  ConfigSet cfg;
  cfg.traj.control_period_s = sc.period;
  WalkingTrajectory walk(cfg.traj);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  std::unique_ptr<DcmTrackingController> ctrl;
  const double w = cfg.traj.dcm.omega();
  if (sc.mpc)
    ctrl = std::make_unique<DcmMpc>(cfg.ctrl.mpc, w, cfg.ctrl.dcm, sc.period);
  else
    ctrl = std::make_unique<DcmController>(cfg.ctrl.dcm, sc.period);
  testing::LipmPlant plant;
  plant.omega = w / std::sqrt(sc.height_ratio);
  trajectory::WalkingReference ref;
  walk.evaluate(0.0, ref);
  plant.x = ref.dcm.com;
  plant.zmp = ref.dcm.zmp;
  ctrl->reset(plant.zmp);
  if (sc.walking) walk.setCommand(PlannerCommand::velocity(0.1, 0.0, 4.0), 0.0);
  SupportPolygon feet, box;
  Stats st;
  const int n = static_cast<int>(std::lround((sc.t_push + 2.0) / sc.period));
  bool pushed = false;
  for (int k = 0; k <= n; ++k) {
    const double t = k * sc.period;
    if (!pushed && t >= sc.t_push - 1e-12) {
      plant.v += w * sc.push;  // measured DCM (model omega) jumps by `push`
      pushed = true;
    }
    walk.advance(t);
    const Eigen::Vector2d dcm = plant.x + plant.v / w;
    const DcmControlOutput& u = ctrl->update({t, dcm, &walk});
    walk.supportPolygonAt(t, cfg.traj.feet.sole, feet);
    walk.supportPolygonAt(t, cfg.traj.feet.zmp_box, box);
    st.feet_violation = std::max(st.feet_violation, feet.violation(u.zmp_W));
    st.box_violation = std::max(st.box_violation, box.violation(u.zmp_W));
    st.demanded_box_violation = std::max(st.demanded_box_violation, box.violation(u.zmp_demanded_W));
    st.saturated_cycles += u.saturated ? 1 : 0;
    st.solver_failures += u.solver_ok ? 0 : 1;
    st.max_solve_s = std::max(st.max_solve_s, u.solve_time_s);
    st.sum_solve_s += u.solve_time_s;
    ++st.solves;
    const double err = (dcm - walk.dcmAt(t).dcm).norm();
    st.max_error = std::max(st.max_error, err);
    if (t >= sc.t_push + 1.0) st.error_after = std::max(st.error_after, err);
    plant.step(u.zmp_W, feet, sc.period);
  }
  std::printf("%s h%.1f push(%.3f,%.3f) dt%.3f: err_after %.4f max %.4f feet %.4f box %.4f dem %.4f sat %d fail %d solve mean %.1f us max %.1f us\n",
              sc.mpc ? "mpc" : "ins", sc.height_ratio, sc.push.x(), sc.push.y(), sc.period, st.error_after,
              st.max_error, st.feet_violation, st.box_violation, st.demanded_box_violation, st.saturated_cycles,
              st.solver_failures, 1e6 * st.sum_solve_s / st.solves, 1e6 * st.max_solve_s);
  return st;
}

void expectRecovers(const Scenario& sc) {
  const Stats st = run(sc);
  SCOPED_TRACE(std::string(sc.mpc ? "mpc" : "instantaneous") + " height x" + std::to_string(sc.height_ratio));
  EXPECT_GT(st.max_error, 0.025) << "the push happened";
  EXPECT_LT(st.error_after, 0.005) << "DCM error 1 s after the push";
  EXPECT_LE(st.feet_violation, 1e-9) << "ZMP within the feet";
  EXPECT_EQ(st.solver_failures, 0);
}

Scenario standing(bool mpc, double height_ratio) {
  Scenario sc;
  sc.mpc = mpc;
  sc.height_ratio = height_ratio;
  sc.walking = false;
  sc.t_push = 1.0;
  return sc;
}

// Push of 0.03 m (DCM jump) in mid single support while walking, exact model.
TEST(ClosedLoop, InstantaneousRecoversFromAPushWhileWalking) { expectRecovers({false, 1.0}); }
TEST(ClosedLoop, MpcRecoversFromAPushWhileWalking) { expectRecovers({true, 1.0}); }
TEST(ClosedLoop, LateralPushWhileWalkingBothControllers) {
  expectRecovers({false, 1.0, {0.0, 0.03}});
  expectRecovers({true, 1.0, {0.0, 0.03}});
}
// 20 % CoM-height error (true height 1.2x and 0.8x the model's), push while standing.
TEST(ClosedLoop, InstantaneousRecoversWithComHeightErrorStanding) {
  expectRecovers(standing(false, 1.2));
  expectRecovers(standing(false, 0.8));
}
TEST(ClosedLoop, MpcRecoversWithComHeightErrorStanding) {
  expectRecovers(standing(true, 1.2));
  expectRecovers(standing(true, 0.8));
}
// 20 % CoM-height error while walking: the MPC meets 5 mm; the instantaneous law keeps a periodic
// tracking error of ~7-10 mm (the model error forces it every step; an integral does not help),
// so its bound here is the measured figure with margin, not 5 mm.
TEST(ClosedLoop, MpcWithComHeightErrorWhileWalkingStaysBounded) {
  // With a wrong omega the plan's ZMP is off and the feedback gain sets the remaining error. The MPC's
  // near-deadbeat gain before issue 14 (5.9) kept it under 5 mm; at the gain of its ZMP weight (2.15,
  // dcm_mpc.hpp) it is 6.1 / 6.7 mm, under the instantaneous law's (Kp 1.8: 7.6 / 8.4 mm).
  for (double ratio : {1.2, 0.8}) {
    const Stats mpc = run({true, ratio}), inst = run({false, ratio});
    EXPECT_GT(mpc.max_error, 0.025) << "the push happened";
    EXPECT_LT(mpc.error_after, 0.008);
    EXPECT_LT(mpc.error_after, inst.error_after);
    EXPECT_LE(mpc.feet_violation, 1e-9);
    EXPECT_EQ(mpc.solver_failures, 0);
  }
}
TEST(ClosedLoop, InstantaneousWithComHeightErrorWhileWalkingStaysBounded) {
  for (double ratio : {1.2, 0.8}) {
    const Stats st = run({false, ratio});
    EXPECT_LT(st.error_after, 0.012);
    EXPECT_LE(st.feet_violation, 1e-9);
  }
}
TEST(ClosedLoop, WorksAt2msAnd1ms) {
  for (double period : {0.002, 0.001}) {
    Scenario sc;
    sc.period = period;
    expectRecovers(sc);
    sc.mpc = true;
    expectRecovers(sc);
  }
}

TEST(ClosedLoop, MpcStaysInsideWhereTheInstantaneousLawSaturates) {
  // A harder push: the instantaneous law asks for a ZMP outside the ZMP box, is clipped and the
  // robot falls (the DCM diverges); the MPC plans every ZMP of its horizon inside and recovers.
  Scenario sc;
  sc.push = {0.04, 0.0};
  const Stats inst = run(sc);
  EXPECT_GT(inst.saturated_cycles, 0);
  EXPECT_GT(inst.demanded_box_violation, 0.005);
  sc.mpc = true;
  const Stats mpc = run(sc);
  EXPECT_EQ(mpc.saturated_cycles, 0);
  EXPECT_EQ(mpc.solver_failures, 0);
  EXPECT_LE(mpc.box_violation, 1e-7) << "every MPC ZMP inside the box";
  EXPECT_LT(mpc.error_after, 0.005);
  EXPECT_GT(inst.error_after, mpc.error_after);
}

TEST(ClosedLoop, UnperturbedWalkingTracksThePlan) {
  // The residual comes from holding the ZMP over each period while the plan's ZMP moves.
  for (bool mpc : {false, true}) {
    Scenario sc;
    sc.mpc = mpc;
    sc.push.setZero();
    const Stats st = run(sc);
    EXPECT_LT(st.max_error, 0.003) << (mpc ? "mpc" : "instantaneous");
    EXPECT_LE(st.feet_violation, 1e-9);
  }
}

}  // namespace
}  // namespace telewalk::control
