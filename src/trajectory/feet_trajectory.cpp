#include "trajectory/feet_trajectory.hpp"

#include "io/config.hpp"

#include <cassert>
#include <cmath>

namespace telewalk::trajectory {

namespace {
// Cubic with zero end velocities: h(0) = 0, h(1) = 1; and its derivative.
double smooth(double s) { return s * s * (3.0 - 2.0 * s); }
double smoothDot(double s) { return 6.0 * s * (1.0 - s); }

SoleBox readBox(const io::ConfigTable& t, std::string_view kx, std::string_view ky, SoleBox box) {
  if (t.has(kx)) {
    const auto x = t.getDoubleArray(kx, 2);
    if (!(x[0] < x[1])) t.fail(kx, "expected [min, max] with min < max");
    box.x_min = x[0];
    box.x_max = x[1];
  }
  if (t.has(ky)) {
    const auto y = t.getDoubleArray(ky, 2);
    if (!(y[0] < y[1])) t.fail(ky, "expected [min, max] with min < max");
    box.y_min = y[0];
    box.y_max = y[1];
  }
  return box;
}
}  // namespace

FeetTrajectory::Options FeetTrajectory::Options::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"swing_height", "swing_apex_ratio", "sole_x", "sole_y", "zmp_box_x", "zmp_box_y"});
  Options o;
  // Bounded above by the legs (WalkingTrajectory::Options: a quarter of dcm.com_height); 1 m here
  // keeps the spline finite whatever table is read alone.
  o.swing_height = t.getDouble("swing_height", o.swing_height, io::Range{0.0, 1.0, true, false});
  o.swing_apex_ratio = t.getDouble("swing_apex_ratio", o.swing_apex_ratio, io::Range::open(0.0, 1.0));
  o.sole = readBox(t, "sole_x", "sole_y", o.sole);
  o.zmp_box = readBox(t, "zmp_box_x", "zmp_box_y", o.zmp_box);
  if (o.zmp_box.x_min < o.sole.x_min || o.zmp_box.x_max > o.sole.x_max)
    t.fail("zmp_box_x", "the ZMP box must lie inside the sole (sole_x)");
  if (o.zmp_box.y_min < o.sole.y_min || o.zmp_box.y_max > o.sole.y_max)
    t.fail("zmp_box_y", "the ZMP box must lie inside the sole (sole_y)");
  return o;
}

FootState FeetTrajectory::evaluate(Foot foot, double t) const {
  assert(plan_);
  const FootstepPlan& plan = *plan_;
  FootState out;
  const int j = plan.lastStepLiftedBy(t);
  if (j < 0) {
    out.pose = foot == Foot::Left ? plan.left_start : plan.right_start;
    return out;
  }
  const Footstep& step = plan.steps[j];
  if (step.foot != foot || t >= step.t_touchdown_s) {
    out.pose = plan.poseAfter(foot, j + 1);
    return out;
  }
  // Swinging.
  const PlanarPose from = plan.poseAfter(foot, j);
  const PlanarPose& to = step.pose;
  const double T = step.t_touchdown_s - step.t_lift_s;
  const double s = (t - step.t_lift_s) / T;
  const double h = smooth(s), hd = smoothDot(s) / T;
  const double dyaw = wrapAngle(to.yaw - from.yaw);
  out.in_contact = false;
  out.pose = {from.x + h * (to.x - from.x), from.y + h * (to.y - from.y), wrapAngle(from.yaw + h * dyaw)};
  out.v_W = {hd * (to.x - from.x), hd * (to.y - from.y), 0.0};
  out.yaw_rate = hd * dyaw;
  const double a = options_.swing_apex_ratio, H = options_.swing_height;
  if (s < a) {
    const double u = s / a;
    out.z = H * smooth(u);
    out.v_W.z() = H * smoothDot(u) / (a * T);
  } else {
    const double u = (s - a) / (1.0 - a);
    out.z = H * (1.0 - smooth(u));
    out.v_W.z() = -H * smoothDot(u) / ((1.0 - a) * T);
  }
  return out;
}

}  // namespace telewalk::trajectory
