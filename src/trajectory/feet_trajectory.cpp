#include "trajectory/feet_trajectory.hpp"

#include "io/config.hpp"

#include <cassert>
#include <cmath>

namespace telewalk::trajectory {

namespace {
// Cubic with zero end velocities: h(0) = 0, h(1) = 1; and its derivative.
double smooth(double s) { return s * s * (3.0 - 2.0 * s); }
double smoothDot(double s) { return 6.0 * s * (1.0 - s); }

}  // namespace

FeetTrajectory::Options FeetTrajectory::Options::fromConfig(const io::ConfigTable& t) {
  // The soles belong to the robot: a walk config shared by robots must not carry them.
  for (const char* k : {"sole_x", "sole_y"})
    if (t.has(k))
      t.fail(k, "the sole rectangle is part of the robot: remove it here and declare [contact] left_sole_x, "
                "left_sole_y, right_sole_x, right_sole_y in the robot TOML");
  for (const char* k : {"zmp_box_x", "zmp_box_y"})
    if (t.has(k))
      t.fail(k, "the ZMP box is part of the robot: remove it here and declare [contact] left_zmp_x, left_zmp_y, "
                "right_zmp_x, right_zmp_y in the robot TOML (or set zmp_box_ratio)");
  t.rejectUnknownKeys({"swing_height", "swing_apex_ratio", "zmp_box_ratio"});
  Options o;
  // Bounded above by the legs (WalkingTrajectory::Options: a quarter of dcm.com_height); 1 m here
  // keeps the spline finite whatever table is read alone.
  o.swing_height = t.getDouble("swing_height", o.swing_height, io::Range{0.0, 1.0, true, false});
  o.swing_apex_ratio = t.getDouble("swing_apex_ratio", o.swing_apex_ratio, io::Range::open(0.0, 1.0));
  if (t.has("zmp_box_ratio")) {
    const auto r = t.getDoubleArray("zmp_box_ratio", 2, io::Range{0.0, 1.0, true, false});
    o.zmp_box_ratio = {r[0], r[1]};
  }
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
