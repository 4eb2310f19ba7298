#include "teleop/treadmill_app.hpp"

#include <cmath>

#include "io/config.hpp"

namespace telewalk::teleop {

namespace {
double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }
}  // namespace

TreadmillOptions TreadmillOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  t.rejectUnknownKeys({"angle_deadzone_rad", "speed_deadzone_mps", "goal_scale_s", "max_robot_speed_mps",
                       "max_yaw_jump_rad"});
  TreadmillOptions o;
  o.angle_deadzone_rad = t.getDouble("angle_deadzone_rad", o.angle_deadzone_rad, Range{0, 0.5});
  o.speed_deadzone_mps = t.getDouble("speed_deadzone_mps", o.speed_deadzone_mps, Range{0, 1});
  o.goal_scale_s = t.getDouble("goal_scale_s", o.goal_scale_s, Range::open(0, 20));
  o.max_robot_speed_mps = t.getDouble("max_robot_speed_mps", o.max_robot_speed_mps, Range::open(0, 2));
  o.max_yaw_jump_rad = t.getDouble("max_yaw_jump_rad", o.max_yaw_jump_rad, Range::open(0, M_PI));
  return o;
}

void TreadmillApp::align(double user_yaw_rad, double robot_yaw_rad) {
  user0_ = user_yaw_rad;
  robot0_ = robot_yaw_rad;
  last_user_ = user_yaw_rad;
  aligned_ = true;
}

std::optional<Eigen::Vector2d> TreadmillApp::update(double user_speed_mps, double user_yaw_rad, double robot_yaw_rad) {
  if (!aligned_) align(user_yaw_rad, robot_yaw_rad);
  if (std::abs(wrap(user_yaw_rad - last_user_)) > o_.max_yaw_jump_rad) {
    ++rejected_;  // a tracker glitch, not a turn: keep the previous goal
    return std::nullopt;
  }
  last_user_ = user_yaw_rad;
  double err = wrap((user_yaw_rad - user0_) - (robot_yaw_rad - robot0_));
  if (std::abs(err) < o_.angle_deadzone_rad) err = 0;
  double v = user_speed_mps < o_.speed_deadzone_mps ? 0.0 : std::min(user_speed_mps, o_.max_robot_speed_mps);
  // Turning on the spot: the operator turned but stands, so the goal is a point beside the robot.
  if (v == 0 && err != 0) v = o_.speed_deadzone_mps;
  return Eigen::Vector2d(o_.goal_scale_s * v * std::cos(err), o_.goal_scale_s * v * std::sin(err));
}

}  // namespace telewalk::teleop
