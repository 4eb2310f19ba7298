#include "trajectory/unicycle_planner.hpp"

#include "io/config.hpp"

#include <fmt/format.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

namespace telewalk::trajectory {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
}

double UnicyclePlanner::Options::maxSpeed() const {
  return std::sqrt(max_step_length * max_step_length - nominal_width * nominal_width) /
         min_step_duration_s * speed_margin;
}

double UnicyclePlanner::Options::maxYawRate() const {
  return max_angle_variation_deg * kDegToRad / min_step_duration_s * yaw_rate_margin;
}

std::string UnicyclePlanner::Options::check() const {
  if (!(min_width <= nominal_width)) return "nominal_width: must be >= min_width";
  if (!(nominal_width < max_step_length)) return "max_step_length: must be > nominal_width";
  if (!(min_step_length < max_step_length)) return "min_step_length: must be < max_step_length";
  if (!(min_step_duration_s <= nominal_step_duration_s)) return "nominal_step_duration_s: must be >= min_step_duration_s";
  if (!(nominal_step_duration_s <= max_step_duration_s)) return "max_step_duration_s: must be >= nominal_step_duration_s";
  if (!(min_angle_variation_deg < max_angle_variation_deg)) return "min_angle_variation_deg: must be < max_angle_variation_deg";
  if (!(integration_step_s < min_step_duration_s)) return "integration_step_s: must be < min_step_duration_s";
  if (!(horizon_s > max_step_duration_s)) return "horizon_s: must be > max_step_duration_s";
  // Euler on the tracking error e' = -k e gives e <- (1 - k dt) e: monotone only for k dt < 1.
  if (!(integration_step_s * unicycle_gain < 1.0))
    return "integration_step_s: integration_step_s x unicycle_gain must be < 1 (explicit Euler on the tracking law)";
  return {};
}

UnicyclePlanner::Options UnicyclePlanner::Options::fromRobot(const RobotGaitSizes& robot) {
  Options o;
  o.nominal_width = robot.step_width_m;
  o.min_width = robot.min_step_width_m;
  o.max_step_length = robot.max_step_length_m;
  o.max_angle_variation_deg = robot.max_turn_per_step_deg;
  return o;
}

UnicyclePlanner::Options UnicyclePlanner::Options::fromConfig(const io::ConfigTable& t, const RobotGaitSizes* robot) {
  t.rejectUnknownKeys({"horizon_s", "integration_step_s", "unicycle_gain", "reference_point", "min_step_length",
                       "max_step_length", "min_width", "nominal_width", "max_angle_variation_deg",
                       "min_angle_variation_deg", "min_step_duration_s", "nominal_step_duration_s",
                       "max_step_duration_s", "switch_over_swing_ratio", "merge_point_ratio",
                       "start_double_support_s", "final_double_support_s", "speed_margin", "yaw_rate_margin",
                       "stop_tolerance"});
  Options o = robot && robot->step_width_m > 0 ? fromRobot(*robot) : Options{};
  const auto pos = io::Range::positive();
  o.horizon_s = t.getDouble("horizon_s", o.horizon_s, io::Range::between(1.0, 60.0));
  // [1 ms, 100 ms]: the plan preallocates horizon_s / integration_step_s + 2 samples (at most 60 000
  // here; 1e-8 s asked for billions), and a finer step than 1 ms changes no footstep (steps last
  // 0.75 s or more). The Euler step of the tracking law is checked against unicycle_gain below.
  o.integration_step_s = t.getDouble("integration_step_s", o.integration_step_s, io::Range::between(1e-3, 0.1));
  o.unicycle_gain = t.getDouble("unicycle_gain", o.unicycle_gain, pos);
  if (t.has("reference_point")) {
    const auto d = t.getDoubleArray("reference_point", 2);
    if (!(d[0] > 0.0)) t.fail("reference_point", "the tracked point must be ahead of the axle (x > 0)");
    o.reference_point = {d[0], d[1]};
  }
  o.min_step_length = t.getDouble("min_step_length", o.min_step_length, io::Range::nonNegative());
  o.max_step_length = t.getDouble("max_step_length", o.max_step_length, pos);
  o.min_width = t.getDouble("min_width", o.min_width, pos);
  o.nominal_width = t.getDouble("nominal_width", o.nominal_width, pos);
  o.max_angle_variation_deg = t.getDouble("max_angle_variation_deg", o.max_angle_variation_deg, io::Range{0, 90, true, false});
  o.min_angle_variation_deg = t.getDouble("min_angle_variation_deg", o.min_angle_variation_deg, io::Range::nonNegative());
  o.min_step_duration_s = t.getDouble("min_step_duration_s", o.min_step_duration_s, pos);
  o.nominal_step_duration_s = t.getDouble("nominal_step_duration_s", o.nominal_step_duration_s, pos);
  o.max_step_duration_s = t.getDouble("max_step_duration_s", o.max_step_duration_s, pos);
  o.switch_over_swing_ratio = t.getDouble("switch_over_swing_ratio", o.switch_over_swing_ratio, pos);
  o.merge_point_ratio = t.getDouble("merge_point_ratio", o.merge_point_ratio, io::Range::open(0.0, 1.0));
  o.start_double_support_s = t.getDouble("start_double_support_s", o.start_double_support_s, pos);
  o.final_double_support_s = t.getDouble("final_double_support_s", o.final_double_support_s, pos);
  o.speed_margin = t.getDouble("speed_margin", o.speed_margin, io::Range{0.0, 1.0, true, false});
  o.yaw_rate_margin = t.getDouble("yaw_rate_margin", o.yaw_rate_margin, io::Range{0.0, 1.0, true, false});
  o.stop_tolerance = t.getDouble("stop_tolerance", o.stop_tolerance, pos);
  if (const std::string err = o.check(); !err.empty()) {
    const auto colon = err.find(':');
    const std::string key = err.substr(0, colon);
    // A rule broken between the config's keys and the robot's sizes is blamed on the config's key.
    std::string blamed = key;
    if (!t.has(key))
      for (const char* k : {"nominal_width", "min_width", "max_step_length", "max_angle_variation_deg", "min_step_length",
                            "min_angle_variation_deg"})
        if (t.has(k) && err.find(k) != std::string::npos) blamed = k;
    const std::string robot_note =
        robot && robot->step_width_m > 0 && !t.has(key)
            ? fmt::format(" (the robot's gait sizes, {}: step width {:.4f} m, min {:.4f} m, max step length {:.4f} m, "
                          "turn per step {:.1f} deg)", robot->source, robot->step_width_m, robot->min_step_width_m,
                          robot->max_step_length_m, robot->max_turn_per_step_deg)
            : "";
    t.fail(blamed, err.substr(colon + 2) + robot_note);
  }
  return o;
}

UnicyclePlanner::UnicyclePlanner(const Options& options) : options_(options) {
  const int samples = static_cast<int>(std::ceil(options_.horizon_s / options_.integration_step_s)) + 2;
  path_.reserve(samples);
  // Steps fit in horizon / T_min, plus waiting is bounded by the horizon, plus the squaring step.
  max_steps_ = static_cast<int>(std::ceil(options_.horizon_s / options_.min_step_duration_s)) + 2;
}

void UnicyclePlanner::integrate(const PlanarPose& mid, const PlannerCommand& cmd) {
  path_.clear();
  const double dt = options_.integration_step_s;
  const int n = static_cast<int>(std::ceil(options_.horizon_s / dt)) + 1;
  const double v_max = options_.maxSpeed(), w_max = options_.maxYawRate();
  const Eigen::Vector2d d = options_.reference_point;
  const Eigen::Vector2d y_d = cmd.goal_in_world ? cmd.goal_M : mid.transform(cmd.goal_M);
  double x = mid.x, y = mid.y, th = mid.yaw;
  path_end_s_ = 0.0;
  for (int i = 0; i < n; ++i) {
    path_.push_back({x, y, th});
    const double t = i * dt;
    double v = 0.0, w = 0.0;
    const double c = std::cos(th), s = std::sin(th);
    switch (cmd.type) {
      case PlannerCommand::Type::Goal: {
        const Eigen::Vector2d p_track(x + c * d.x() - s * d.y(), y + s * d.x() + c * d.y());
        const Eigen::Vector2d e = p_track - y_d;
        if (e.norm() > options_.stop_tolerance) {
          const Eigen::Vector2d yd_dot = -options_.unicycle_gain * e;
          // y_dot = B u, B = [c, -s dx - c dy; s, c dx - s dy]
          Eigen::Matrix2d B;
          B << c, -s * d.x() - c * d.y(), s, c * d.x() - s * d.y();
          const Eigen::Vector2d u = B.inverse() * yd_dot;
          v = u.x();
          w = u.y();
        }
        break;
      }
      case PlannerCommand::Type::Velocity:
        if (cmd.duration_s < 0.0 || t < cmd.duration_s) {
          v = cmd.v_mps;
          w = cmd.w_radps;
        }
        break;
      case PlannerCommand::Type::Stop:
        break;
    }
    v = std::clamp(v, 0.0, v_max);
    w = std::clamp(w, -w_max, w_max);
    if (std::abs(v) > 1e-9 || std::abs(w) > 1e-9) path_end_s_ = t + dt;
    const double th_mid = th + 0.5 * w * dt;
    x += v * dt * std::cos(th_mid);
    y += v * dt * std::sin(th_mid);
    th += w * dt;
  }
}

PlanarPose UnicyclePlanner::unicycleAt(double t_rel) const {
  const double dt = options_.integration_step_s;
  const double f = std::clamp(t_rel / dt, 0.0, static_cast<double>(path_.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(f), path_.size() - 2);
  const double a = f - static_cast<double>(i);
  const UnicycleSample& p = path_[i];
  const UnicycleSample& q = path_[i + 1];
  return {p.x + a * (q.x - p.x), p.y + a * (q.y - p.y), p.theta + a * (q.theta - p.theta)};
}

bool UnicyclePlanner::feasible(const PlanarPose& stance, Foot foot, const PlanarPose& c) const {
  const Eigen::Vector2d rel = stance.inverseTransform(c.position());
  constexpr double eps = 1e-12;
  return lateralSign(foot) * rel.y() >= options_.min_width - eps && rel.norm() <= options_.max_step_length + eps &&
         std::abs(wrapAngle(c.yaw - stance.yaw)) <= options_.max_angle_variation_deg * kDegToRad + eps;
}

PlanarPose UnicyclePlanner::project(const PlanarPose& stance, Foot foot, const PlanarPose& c) const {
  const double max_yaw = options_.max_angle_variation_deg * kDegToRad;
  const double L = options_.max_step_length;
  const double sgn = lateralSign(foot);
  const Eigen::Vector2d rel = stance.inverseTransform(c.position());
  const double ry = sgn * std::clamp(sgn * rel.y(), options_.min_width, L);
  const double x_max = std::sqrt(std::max(0.0, L * L - ry * ry));
  const double rx = std::clamp(rel.x(), -x_max, x_max);
  const Eigen::Vector2d p = stance.transform({rx, ry});
  return {p.x(), p.y(), stance.yaw + std::clamp(wrapAngle(c.yaw - stance.yaw), -max_yaw, max_yaw)};
}

void UnicyclePlanner::plan(const PlannerStart& start, const PlannerCommand& command, FootstepPlan& out) {
  const Options& o = options_;
  const PlanarPose mid = midFeetFrame(start.left, start.right);
  integrate(mid, command);
  out.t_start_s = start.t_start_s;
  out.left_start = start.left;
  out.right_start = start.right;
  out.steps.clear();
  out.steps.reserve(max_steps_);

  std::array<PlanarPose, 2> feet{start.left, start.right};
  Foot swing = start.first_swing;
  if (start.choose_first_swing) {
    const PlanarPose u = unicycleAt(o.nominal_step_duration_s);
    const Eigen::Vector2d rel = mid.inverseTransform(u.position());
    const double side = wrapAngle(u.yaw - mid.yaw) + rel.y();
    if (std::abs(side) > 1e-6) swing = side > 0.0 ? Foot::Left : Foot::Right;
  }
  const double t0 = start.t_start_s;
  const double ds0 = start.initial_double_support_s < 0.0 ? o.start_double_support_s : start.initial_double_support_s;
  const double half_width = 0.5 * o.nominal_width;
  const double min_yaw = o.min_angle_variation_deg * kDegToRad;

  // Durations to try, nominal first, then alternately shorter and longer.
  std::array<double, 9> durations{};
  durations[0] = o.nominal_step_duration_s;
  for (int i = 1; i <= 4; ++i) {
    durations[2 * i - 1] = o.nominal_step_duration_s - (o.nominal_step_duration_s - o.min_step_duration_s) * i / 4.0;
    durations[2 * i] = o.nominal_step_duration_s + (o.max_step_duration_s - o.nominal_step_duration_s) * i / 4.0;
  }
  auto footOnPath = [&](Foot f, double t_abs) {
    const PlanarPose u = unicycleAt(t_abs - t0);
    const Eigen::Vector2d p = u.transform({0.0, lateralSign(f) * half_width});
    return PlanarPose{p.x(), p.y(), u.yaw};
  };
  auto bigEnough = [&](const PlanarPose& from, const PlanarPose& to) {
    return (to.position() - from.position()).norm() >= o.min_step_length ||
           std::abs(wrapAngle(to.yaw - from.yaw)) >= min_yaw;
  };

  double t_last_touchdown = t0;  // for the first step the lift is fixed at t0 + ds0 instead
  double wait = 0.0;             // extra double support while the path is too slow for a step
  const int capacity = max_steps_ - 1;  // keep one slot for the squaring step
  // A stop only squares the feet; other commands follow the unicycle path first.
  while (command.type != PlannerCommand::Type::Stop && static_cast<int>(out.steps.size()) < capacity) {
    const bool first = out.steps.empty();
    const PlanarPose& stance = feet[index(otherFoot(swing))];
    const PlanarPose& from = feet[index(swing)];
    bool found = false, any_big = false;
    Footstep chosen, fallback;
    for (double T : durations) {
      const double lift = (first ? t0 + ds0 : t_last_touchdown + o.doubleSupport(T)) + wait;
      const double td = lift + o.singleSupport(T);
      const PlanarPose cand = footOnPath(swing, td);
      if (!bigEnough(from, cand)) continue;
      if (!any_big) {
        any_big = true;
        fallback = {swing, project(stance, swing, cand), lift, td};
      }
      if (feasible(stance, swing, cand)) {
        chosen = {swing, cand, lift, td};
        found = true;
        break;
      }
    }
    if (!found && any_big) {
      chosen = fallback;
      found = true;
    }
    if (!found) {
      // Every candidate is too small: stop if the path has nothing left for this foot, else wait.
      const double t_base = first ? t0 + ds0 : t_last_touchdown;
      const PlanarPose at_end = footOnPath(swing, t0 + o.horizon_s);
      if (t_base + wait - t0 >= path_end_s_ || !bigEnough(from, at_end) || t_base + wait - t0 > o.horizon_s) break;
      wait += 0.1;
      continue;
    }
    wait = 0.0;
    out.steps.push_back(chosen);
    feet[index(swing)] = chosen.pose;
    t_last_touchdown = chosen.t_touchdown_s;
    swing = otherFoot(swing);
    if (t_last_touchdown - t0 > o.horizon_s) break;
  }

  // Square the feet: the next swing foot lands beside the stance foot, parallel, at nominal width.
  {
    const PlanarPose& stance = feet[index(otherFoot(swing))];
    const Eigen::Vector2d p = stance.transform({0.0, lateralSign(swing) * o.nominal_width});
    const PlanarPose target{p.x(), p.y(), stance.yaw};
    const PlanarPose& from = feet[index(swing)];
    if ((target.position() - from.position()).norm() > 1e-3 || std::abs(wrapAngle(target.yaw - from.yaw)) > 1e-3) {
      const double T = o.nominal_step_duration_s;
      const double lift = out.steps.empty() ? t0 + ds0 : t_last_touchdown + o.doubleSupport(T);
      out.steps.push_back({swing, target, lift, lift + o.singleSupport(T)});
      t_last_touchdown = lift + o.singleSupport(T);
    }
  }
  out.t_end_s = (out.steps.empty() ? t0 : t_last_touchdown) + o.final_double_support_s;
}

}  // namespace telewalk::trajectory
