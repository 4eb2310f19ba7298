#include "trajectory/walking_trajectory.hpp"

#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace telewalk::trajectory {

namespace {

// The sole rectangle scaled by `ratio` about its centre.
SoleRect scaled(const SoleRect& r, const Eigen::Vector2d& ratio) {
  const double cx = 0.5 * (r.x_min + r.x_max), cy = 0.5 * (r.y_min + r.y_max);
  const double hx = 0.5 * ratio.x() * (r.x_max - r.x_min), hy = 0.5 * ratio.y() * (r.y_max - r.y_min);
  return {cx - hx, cx + hx, cy - hy, cy + hy};
}

}  // namespace

WalkingTrajectory::Options WalkingTrajectory::Options::fromConfig(const io::ConfigTable& root,
                                                                  const RobotWalkingGeometry* robot) {
  Options o;
  if (auto t = root.optionalTable("walking")) {
    t->rejectUnknownKeys({"control_period_s"});
    // [0.1 ms, 100 ms]: the buffers of a run hold one sample per period (1e-300 s asked for 1e300
    // of them), the simulated plant's own period range ([sim] period_s) starts at 0.1 ms, and above
    // 100 ms the DCM (time constant 1/omega ~ 0.23 s for the iCub) is no longer sampled finely.
    o.control_period_s = t->getDouble("control_period_s", o.control_period_s, io::Range::between(1e-4, 0.1));
  }
  const auto planner_t = root.optionalTable("planner");
  if (planner_t) o.planner = UnicyclePlanner::Options::fromConfig(*planner_t, robot ? &robot->gait : nullptr);
  else if (robot && robot->gait.step_width_m > 0) o.planner = UnicyclePlanner::Options::fromRobot(robot->gait);
  if (auto t = root.optionalTable("feet")) o.feet = FeetTrajectory::Options::fromConfig(*t);
  const auto dcm_t = root.optionalTable("dcm");
  if (dcm_t) o.dcm = DcmTrajectory::Options::fromConfig(*dcm_t);
  if (robot) {
    o.feet.sole = robot->sole;
    o.feet.zmp_box = robot->has_zmp_box ? robot->zmp_box
                                        : SoleBox{scaled(robot->sole.left, o.feet.zmp_box_ratio),
                                                  scaled(robot->sole.right, o.feet.zmp_box_ratio)};
    if (!(dcm_t && dcm_t->has("zmp_offset"))) o.dcm.zmp_offset = robot->zmp_offset;
    if (dcm_t && dcm_t->has("com_height")) {
      const double off = std::abs(o.dcm.com_height - robot->com_height_m) / robot->com_height_m;
      if (off > 0.05)
        o.warnings.push_back(fmt::format("[dcm] com_height = {:.3f} m overrides the model's {:.3f} m at the home posture "
                                         "({:.1f} % off)",
                                         o.dcm.com_height, robot->com_height_m, 100 * off));
    } else {
      o.dcm.com_height = robot->com_height_m;
    }
  }
  // The nominal ZMP of the plan inside both feet's ZMP boxes (y mirrored for the right): outside them
  // every whole-body QP fails (zmp_offset = [0.4, 0] "completed" a walk after 834 of 834 failures).
  for (const Foot foot : {Foot::Left, Foot::Right}) {
    const SoleRect& b = o.feet.zmp_box.of(foot);
    const double x = o.dcm.zmp_offset.x(), y = lateralSign(foot) * o.dcm.zmp_offset.y();
    if (x >= b.x_min && x <= b.x_max && y >= b.y_min && y <= b.y_max) continue;
    const std::string message =
        fmt::format("({}, {}) m is outside the {} foot's ZMP box [{}, {}] x [{}, {}] m (its sole frame)",
                    o.dcm.zmp_offset.x(), o.dcm.zmp_offset.y(), foot == Foot::Left ? "left" : "right", b.x_min, b.x_max,
                    b.y_min, b.y_max);
    if (dcm_t && dcm_t->has("zmp_offset")) dcm_t->fail("zmp_offset", message);
    const auto feet_t = root.optionalTable("feet");
    if (feet_t && feet_t->has("zmp_box_ratio")) feet_t->fail("zmp_box_ratio", "the robot's nominal ZMP " + message);
    root.fail("dcm", "the robot's nominal ZMP " + message + ": give [dcm] zmp_offset inside it");
  }
  // The swing apex against the legs: the stance leg is bent to hold the CoM at com_height, and the
  // swing leg (as long) lifts its foot only by bending further. Above a quarter of the CoM height
  // (0.13 m for the iCub's 0.51 m; the reference implementation uses 0.02 m) the feet task and the
  // hard CoM task cannot both hold and the robot falls.
  const double max_swing = kMaxSwingHeightRatio * o.dcm.com_height;
  if (o.feet.swing_height > max_swing) {
    const auto t = root.optionalTable("feet");
    const std::string message = fmt::format("expected a value in (0, {:.4g}] m (a quarter of dcm.com_height = {:.4g} m), got {}",
                                            max_swing, o.dcm.com_height, o.feet.swing_height);
    if (t && t->has("swing_height")) t->fail("swing_height", message);
    root.fail("dcm", "com_height too low for the default feet.swing_height: " + message);
  }
  return o;
}

WalkingTrajectory::WalkingTrajectory(const Options& options)
    : options_(options), planner_(options.planner), plans_{Plan(options), Plan(options), Plan(options)} {
  for (Plan& p : plans_) {
    p.feet.setPlan(&p.footsteps);  // the array copy-constructed them: point at our own storage
    p.footsteps.steps.reserve(planner_.maxSteps());
    p.dcm.reserve(planner_.maxSteps());
  }
  reset({0.0, 0.5 * options.planner.nominal_width, 0.0}, {0.0, -0.5 * options.planner.nominal_width, 0.0}, 0.0);
}

void WalkingTrajectory::reset(const PlanarPose& left, const PlanarPose& right, double t_s) {
  Plan& p = plans_[active_];
  p.footsteps.t_start_s = t_s;
  p.footsteps.t_end_s = t_s;
  p.footsteps.left_start = left;
  p.footsteps.right_start = right;
  p.footsteps.steps.clear();
  const Eigen::Vector2d z = 0.5 * (p.dcm.zmpPoint(Foot::Left, left) + p.dcm.zmpPoint(Foot::Right, right));
  p.dcm.compute(p.footsteps, DcmTrajectory::InitialState::atRest(z));
  pending_ = false;
  active_revision_ = ++revision_;
}

double WalkingTrajectory::setCommand(const PlannerCommand& command, double t_now_s) {
  const PlanRequest request = prepareRequest(command, t_now_s);
  computePlan(request);
  installPlan(request, t_now_s);  // cannot be stale: nothing changed in between
  return request.start.t_start_s;
}

PlanRequest WalkingTrajectory::prepareRequest(const PlannerCommand& command, double t_now_s, double lead_s) {
  advance(t_now_s);  // a pending plan already in effect becomes the base
  const Plan& cur = plans_[active_];
  const FootstepPlan& fp = cur.footsteps;
  const double earliest = t_now_s + std::max(options_.control_period_s, lead_s);
  const double ratio = options_.planner.merge_point_ratio;
  const int n = static_cast<int>(fp.steps.size());

  PlanRequest request;
  request.command = command;
  request.t_requested_s = t_now_s;
  request.base_revision = active_revision_;
  PlannerStart& start = request.start;
  bool found = false;
  // Double support k spans [touchdown_k (t_start for k = 0), lift_{k+1} (t_end for k = n)].
  for (int k = 0; k <= n && !found; ++k) {
    const double a = k == 0 ? fp.t_start_s : fp.steps[k - 1].t_touchdown_s;
    const double b = k < n ? fp.steps[k].t_lift_s : fp.t_end_s;
    const double t_merge = a + ratio * (b - a);
    if (t_merge < earliest) continue;
    start.t_start_s = t_merge;
    if (k < n) {
      start.first_swing = fp.steps[k].foot;
      start.initial_double_support_s = b - t_merge;
    } else if (n > 0) {
      start.first_swing = otherFoot(fp.steps[n - 1].foot);
    } else {
      start.choose_first_swing = true;
    }
    found = true;
  }
  if (!found) {  // in the last double support past its merge point, or standing: start at `earliest`
    start.t_start_s = earliest;
    if (n > 0)
      start.first_swing = otherFoot(fp.steps[n - 1].foot);
    else
      start.choose_first_swing = true;
  }
  const ContactState contacts = fp.contactAt(start.t_start_s);
  start.left = contacts.left;
  start.right = contacts.right;
  request.dcm_start = DcmTrajectory::InitialState::from(cur.dcm.evaluate(start.t_start_s));
  // The slot neither in effect nor pending (3 slots: one is always free).
  for (int s = 0; s < static_cast<int>(plans_.size()); ++s)
    if (s != active_ && !(pending_ && s == pending_slot_)) {
      request.slot = s;
      break;
    }
  return request;
}

void WalkingTrajectory::computePlan(const PlanRequest& request) {
  Plan& next = plans_[request.slot];
  planner_.plan(request.start, request.command, next.footsteps);
  next.dcm.compute(next.footsteps, request.dcm_start);
}

bool WalkingTrajectory::installPlan(const PlanRequest& request, double t_now_s) {
  advance(t_now_s);
  if (request.base_revision != active_revision_ || request.start.t_start_s < t_now_s || request.slot < 0 ||
      request.slot == active_)
    return false;
  pending_slot_ = request.slot;
  pending_ = true;
  switch_time_s_ = request.start.t_start_s;
  pending_revision_ = ++revision_;
  return true;
}

void WalkingTrajectory::advance(double t_s) {
  if (pending_ && t_s >= switch_time_s_) {
    active_ = pending_slot_;
    pending_ = false;
    active_revision_ = pending_revision_;
  }
}

void WalkingTrajectory::evaluate(double t_s, WalkingReference& out) const {
  const Plan& p = planAt(t_s);
  out.t_s = t_s;
  out.dcm = p.dcm.evaluate(t_s);
  out.com_height = p.dcm.options().com_height;
  out.left = p.feet.evaluate(Foot::Left, t_s);
  out.right = p.feet.evaluate(Foot::Right, t_s);
  out.phase = p.footsteps.contactAt(t_s).phase;
}

void WalkingTrajectory::supportPolygonAt(double t_s, const SoleBox& box, SupportPolygon& out) const {
  const ContactState c = contactAt(t_s);
  out.setFromFeet(box, c.left_in_contact ? &c.left : nullptr, c.right_in_contact ? &c.right : nullptr);
}

}  // namespace telewalk::trajectory
