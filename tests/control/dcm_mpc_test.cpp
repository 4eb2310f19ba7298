// The DCM MPC's QP (issue 14): each sample's ZMP u_k is held over [t + k dT, t + (k+1) dT), so it must
// lie inside the support polygon of every instant of its sample, also where the sample reaches over a
// lift-off or a touchdown; on the plan its answer is the plan's ZMP; and its feedback gain is moderate.
// A LIPM walk (tests/control/lipm_plant.hpp) with the MPC in the loop.
#include "control/dcm_mpc.hpp"
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "lipm_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace telewalk::control {
namespace {

struct Loaded {
  io::ConfigFile file;
  WalkingLayersOptions o;
};

Loaded load() {
  auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  WalkingLayersOptions o = loadWalkingLayers(file.root());
  return {std::move(file), o};
}

struct SampleCheck {
  double max_violation = -1.0;      ///< of any u_k to the ZMP-box polygon at any of 5 instants of its sample
  int straddling_samples = 0;       ///< samples checked whose contacts change inside them
  double max_zmp_step = 0.0;        ///< |u(t) - u(t - dt)| of the applied ZMP, over the walk
  double max_dcm_error = 0.0;
};

SampleCheck walkAndCheckEverySample(const DcmMpc::Options& mpc_options, double push_s, const Eigen::Vector2d& push) {
  const Loaded l = load();
  const WalkingLayersOptions& o = l.o;
  const double dt = o.trajectory.control_period_s, dT = mpc_options.sampling_s;
  const int N = mpc_options.horizon_samples;
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  DcmMpc mpc(mpc_options, o.trajectory.dcm.omega(), o.control.dcm, dt);
  testing::LipmPlant lipm;
  lipm.omega = o.trajectory.dcm.omega();
  trajectory::WalkingReference ref;
  walk.evaluate(0.0, ref);
  lipm.x = lipm.zmp = ref.dcm.com;
  mpc.reset(lipm.zmp);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.05, 4.0), 0.0);
  trajectory::SupportPolygon feet, box;
  SampleCheck c;
  Eigen::Vector2d u_last = lipm.zmp;
  for (int i = 0; i <= static_cast<int>(std::lround(5.0 / dt)); ++i) {
    const double t = i * dt;
    walk.advance(t);
    walk.evaluate(t, ref);
    if (std::abs(t - push_s) < 0.5 * dt) lipm.v += lipm.omega * push;
    const Eigen::Vector2d dcm = lipm.x + lipm.v / lipm.omega;
    const DcmControlOutput& out = mpc.update({t, dcm, &walk});
    EXPECT_TRUE(out.solver_ok) << t;
    const Eigen::VectorXd& x = mpc.lastResult().x;
    for (int k = 0; k < N; ++k) {
      const Eigen::Vector2d u = x.segment<2>(2 * k);
      const int n0 = walk.contactAt(t + k * dT).phase, n1 = walk.contactAt(t + (k + 1) * dT - 1e-9).phase;
      if (n0 != n1) ++c.straddling_samples;
      for (int j = 0; j < 5; ++j) {
        const double tj = t + (k + j / 4.0) * dT - (j == 4 ? 1e-9 : 0.0);
        walk.supportPolygonAt(tj, o.trajectory.feet.zmp_box, box);
        c.max_violation = std::max(c.max_violation, box.violation(u));
      }
    }
    if (i > 0) c.max_zmp_step = std::max(c.max_zmp_step, (out.zmp_W - u_last).norm());
    u_last = out.zmp_W;
    if (t > 0.5) c.max_dcm_error = std::max(c.max_dcm_error, (dcm - ref.dcm.dcm).norm());
    walk.supportPolygonAt(t, o.trajectory.feet.sole, feet);
    lipm.step(out.zmp_W, feet, dt);
  }
  return c;
}

TEST(DcmMpc, EverySampleZmpIsInsideThePolygonOfItsWholeSample) {
  const Loaded l = load();
  // A push 45 ms before the lift-off at 1.405 s towards the foot that lifts: the QP wants the ZMP
  // under that foot for the rest of the double support, and the sample over the lift-off must not
  // have it there. The property holds for any weights: with W = 0 (the near-deadbeat QP) u_k roams
  // the whole polygon.
  for (const double zmp_weight : {l.o.control.mpc.zmp_weight, 0.0})
  for (const Eigen::Vector2d& push : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, -0.03)}) {
    DcmMpc::Options opt = l.o.control.mpc;
    opt.zmp_weight = zmp_weight;
    const SampleCheck c = walkAndCheckEverySample(opt, 1.36, push);
    std::printf("W %.1f, push (%.2f, %.2f): every u_k to its sample's polygons %.2e m (%d samples over a contact change), "
                "applied ZMP change per cycle %.4f m, max DCM error %.4f m\n",
                zmp_weight, push.x(), push.y(), c.max_violation, c.straddling_samples, c.max_zmp_step, c.max_dcm_error);
    EXPECT_GT(c.straddling_samples, 100) << "the walk must exercise samples over lift-offs and touchdowns";
    EXPECT_LE(c.max_violation, 1e-9);
    EXPECT_LT(c.max_dcm_error, push.norm() > 0 ? 0.04 : 0.01);
  }
}

TEST(DcmMpc, OnThePlanItAppliesThePlansZmp) {
  // The measured DCM is the planned one every cycle: u_ref,k is consistent with the DCM reference, so
  // the cost is zero at u = u_ref where the polygons allow it; u_0 is applied for one control period,
  // so with the plan's ZMP at t in place of u_ref,0 the applied ZMP is the plan's.
  const Loaded l = load();
  const WalkingLayersOptions& o = l.o;
  const double dt = o.trajectory.control_period_s;
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  DcmMpc mpc(o.control.mpc, o.trajectory.dcm.omega(), o.control.dcm, dt);
  mpc.reset(walk.dcmAt(0.0).zmp);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.0, 3.0), 0.0);
  double max_gap = 0.0;
  for (int i = 0; i <= static_cast<int>(std::lround(4.0 / dt)); ++i) {
    const double t = i * dt;
    walk.advance(t);
    const DcmControlOutput& out = mpc.update({t, walk.dcmAt(t).dcm, &walk});
    max_gap = std::max(max_gap, (out.zmp_W - walk.dcmAt(t).zmp).norm());
    EXPECT_NEAR((mpc.predictedDcm(1) - walk.dcmAt(t + o.control.mpc.sampling_s).dcm).norm(), 0.0, 2e-3) << t;
  }
  std::printf("applied ZMP to the plan's: %.2e m max\n", max_gap);
  EXPECT_LT(max_gap, 1e-3);
}

TEST(DcmMpc, ZmpWeightSetsAModerateDcmGain) {
  // One cycle from the plan with a DCM error e: du_0 / de is the MPC's DCM feedback gain (the
  // instantaneous law's Kp). Without W the QP meets the reference one sample ahead: ~a / (a - 1).
  const Loaded l = load();
  const WalkingLayersOptions& o = l.o;
  const double dt = o.trajectory.control_period_s, w = o.trajectory.dcm.omega();
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  walk.advance(0.0);
  const double t = 0.3, e = 0.002;  // standing, the ZMP well inside the feet
  const auto gain = [&](double zmp_weight) {
    DcmMpc::Options opt = o.control.mpc;
    opt.zmp_weight = zmp_weight;
    DcmMpc mpc(opt, w, o.control.dcm, dt);
    mpc.reset(walk.dcmAt(t).zmp);
    const Eigen::Vector2d u0 = mpc.update({t, walk.dcmAt(t).dcm, &walk}).zmp_W;
    mpc.reset(walk.dcmAt(t).zmp);
    const Eigen::Vector2d u1 = mpc.update({t, walk.dcmAt(t).dcm + Eigen::Vector2d(e, 0.0), &walk}).zmp_W;
    return (u1.x() - u0.x()) / e;
  };
  const double a = std::exp(w * o.control.mpc.sampling_s);
  const double g0 = gain(0.0), g1 = gain(o.control.mpc.zmp_weight);
  std::printf("du_0/dxi_0: W = 0: %.2f (a / (a - 1) = %.2f), W = %.1f: %.2f\n", g0, a / (a - 1), o.control.mpc.zmp_weight, g1);
  EXPECT_GT(g0, 0.9 * a / (a - 1) - 1.0);
  EXPECT_GT(g1, 1.0) << "a gain above 1 is needed to stabilise the DCM";
  EXPECT_LT(g1, 2.5);
}

}  // namespace
}  // namespace telewalk::control
