// The simplified-model block end to end: DCM controller (either type) + ZMP-CoM controller driving
// a position-controlled robot model: its CoM follows the commanded CoM (x*, x_d*) through a stiff PD
// servo (the joint position loops), the ZMP is what the resulting CoM acceleration implies
// (r = x - x_dd / omega^2), clipped to the feet (where it cannot go, the LIPM takes over).
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace telewalk::control {
namespace {

struct ChainStats {
  double max_dcm_error = 0.0;
  double max_zmp_violation = -1.0;
  double final_com_error = 0.0;
  double max_clip = 0.0;     ///< largest distance the plant had to move the servo's ZMP into the feet
  double t_max_error = 0.0;
  double max_box_violation = -1.0;  ///< desired ZMP against the ZMP boxes of the planned contacts
  double max_zmp_step = 0.0;        ///< largest |u(t) - u(t - period)| with the same planned contacts (chatter)
  double max_zmp_step_switch = 0.0; ///< the same across a support switch
  ZmpStats controller_stats;        ///< what the controller measured of the same
};

ChainStats runChain(SimplifiedModelController::Type type, double period, double servo_bandwidth, double push,
                    double zmp_cutoff_hz = -1.0) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  WalkingLayersOptions o = loadWalkingLayers(file.root());
  o.control.type = type;
  if (zmp_cutoff_hz >= 0.0) o.control.zmp_com.measured_zmp_cutoff_hz = zmp_cutoff_hz;
  o.trajectory.control_period_s = period;
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  SimplifiedModelController ctrl(o.control, o.trajectory);
  const double w = ctrl.omega();
  trajectory::WalkingReference ref;
  walk.evaluate(0.0, ref);
  Eigen::Vector2d x = ref.dcm.com, v = Eigen::Vector2d::Zero(), a = Eigen::Vector2d::Zero();
  SimplifiedModelMeasurement m{x, v, x};
  ctrl.reset(m);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.0, 3.0), 0.0);
  trajectory::SupportPolygon feet;
  ChainStats st;
  trajectory::SupportPolygon boxes;
  Eigen::Vector2d u_last = Eigen::Vector2d::Zero();
  bool contact_last[2] = {true, true};
  const int n = static_cast<int>(std::lround(7.0 / period));
  for (int k = 0; k <= n; ++k) {
    const double t = k * period;
    if (push > 0 && std::abs(t - 2.4) < 0.5 * period) v.x() += w * push;
    walk.advance(t);
    m = {x, v, x - a / (w * w)};  // ZMP "from the F/T sensors" of the last substep
    const WholeBodyReference& out = ctrl.update(t, walk, m);
    EXPECT_TRUE(out.solver_ok);
    // Outputs for the whole-body QP: feet from the plan, CoM height constant.
    walk.evaluate(t, ref);
    EXPECT_EQ(out.left.in_contact, ref.left.in_contact);
    EXPECT_NEAR(out.right.X_WSole.translation().x(), ref.right.pose.x, 1e-15);
    EXPECT_NEAR(out.com_position_W.z(), 0.53, 1e-15);
    const double err = (out.dcm_measured_W - ref.dcm.dcm).norm();
    if (err > st.max_dcm_error) {
      st.max_dcm_error = err;
      st.t_max_error = t;
    }
    walk.supportPolygonAt(t, o.trajectory.feet.sole, feet);
    st.max_zmp_violation = std::max(st.max_zmp_violation, feet.violation(out.zmp_W));
    walk.supportPolygonAt(t, o.trajectory.feet.zmp_box, boxes);
    st.max_box_violation = std::max(st.max_box_violation, boxes.violation(out.zmp_W));
    const double step = (out.zmp_W - u_last).norm();
    if (k > 0 && ref.left.in_contact == contact_last[0] && ref.right.in_contact == contact_last[1])
      st.max_zmp_step = std::max(st.max_zmp_step, step);
    else if (k > 0)
      st.max_zmp_step_switch = std::max(st.max_zmp_step_switch, step);
    u_last = out.zmp_W;
    contact_last[0] = ref.left.in_contact;
    contact_last[1] = ref.right.in_contact;
    // Robot: critically damped PD servo of the CoM on (x*, x_d*), ZMP clipped to the feet.
    const double kp = servo_bandwidth * servo_bandwidth, kd = 2.0 * servo_bandwidth;
    const int sub = 10;
    for (int j = 0; j < sub; ++j) {
      a = kp * (out.com_position_W.head<2>() - x) + kd * (out.com_velocity_W.head<2>() - v);
      const Eigen::Vector2d r = x - a / (w * w), rc = feet.project(r);
      if ((rc - r).squaredNorm() > 0.0) a = w * w * (x - rc);
      st.max_clip = std::max(st.max_clip, (rc - r).norm());
      v += a * (period / sub);
      x += v * (period / sub);
    }
  }
  st.final_com_error = (x - walk.dcmAt(n * period).com).norm();
  st.controller_stats = ctrl.zmpStats();
  std::printf("chain %s dt %.3f servo %.0f rad/s push %.2f: max DCM error %.4f m at %.2f s, desired ZMP outside the feet by %.4f m, plant clipped %.4f m, final CoM error %.4f m; ZMP to the ZMP boxes %.4f m, change per cycle %.4f m (%.4f m at switches)\n",
              type == SimplifiedModelController::Type::Mpc ? "mpc" : "instantaneous", period, servo_bandwidth, push,
              st.max_dcm_error, st.t_max_error, st.max_zmp_violation, st.max_clip, st.final_com_error,
              st.max_box_violation, st.max_zmp_step, st.max_zmp_step_switch);
  (void)servo_bandwidth;
  return st;
}

TEST(SimplifiedModel, BothControllersWalkTheChainToRest) {
  for (auto type : {SimplifiedModelController::Type::Instantaneous, SimplifiedModelController::Type::Mpc}) {
    const ChainStats st = runChain(type, 0.01, 20.0, 0.0);
    EXPECT_LT(st.max_dcm_error, 0.01);
    // Neither law asks the servo for a CoM acceleration the feet cannot carry. The MPC without its
    // ZMP weight (dcm_mpc.hpp: a near-deadbeat gain of 5.9) rang at 50 Hz here: its ZMP changed by up
    // to 5.2 cm from one cycle to the next and the plant clipped 0.19 m; now 6.3 mm and 0, as the
    // instantaneous law (6.3 mm).
    EXPECT_LE(st.max_clip, 1e-9);
    EXPECT_LE(st.max_zmp_violation, 1e-9) << "desired ZMP within the feet";
    EXPECT_LE(st.max_box_violation, 1e-9) << "desired ZMP within the ZMP boxes";
    EXPECT_LT(st.max_zmp_step, 0.01) << "chatter within a support phase";
    EXPECT_LT(st.max_zmp_step_switch, 0.01);
    EXPECT_LT(st.final_com_error, 0.005);
    // The controller's own statistics see the same.
    const ZmpStats& c = st.controller_stats;
    EXPECT_EQ(c.cycles, std::lround(7.0 / 0.01) + 1);
    EXPECT_NEAR(c.max_step_m, st.max_zmp_step, 1e-12);
    EXPECT_NEAR(c.max_step_switch_m, st.max_zmp_step_switch, 1e-12);
    EXPECT_NEAR(c.max_violation_m, std::max(0.0, st.max_box_violation), 1e-12);
    EXPECT_GT(c.rms_step_m, 0.0);
    EXPECT_LE(c.rms_step_m, c.max_step_m);
    EXPECT_EQ(c.clipped_cycles, 0);
  }
}

TEST(SimplifiedModel, UnfilteredMeasuredZmpOscillatesOnAStiffServo) {
  // Documents why [zmp_com_controller] measured_zmp_cutoff_hz exists (see zmp_com_controller.hpp).
  const ChainStats st = runChain(SimplifiedModelController::Type::Instantaneous, 0.01, 20.0, 0.0, 0.0);
  EXPECT_GT(st.max_clip, 0.1);
}

TEST(SimplifiedModel, ChainRecoversFromAPush) {
  for (auto type : {SimplifiedModelController::Type::Instantaneous, SimplifiedModelController::Type::Mpc}) {
    const ChainStats st = runChain(type, 0.01, 20.0, 0.02);
    EXPECT_LT(st.max_dcm_error, 0.03);
    EXPECT_LE(st.max_zmp_violation, 1e-9);
    EXPECT_LT(st.final_com_error, 0.005);
  }
}

}  // namespace
}  // namespace telewalk::control
