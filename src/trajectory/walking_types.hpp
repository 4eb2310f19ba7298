#pragma once
/// @file walking_types.hpp
/// Small value types shared by the trajectory layer. Units are SI (m, s, rad). The world frame W is
/// z up; a planar pose is the (x, y, yaw) of a sole frame (l_sole / r_sole: x forward, y left, z up
/// at the sole) in W, with z = 0 on flat ground.
#include <Eigen/Core>

#include <cmath>
#include <numbers>

namespace telewalk::trajectory {

enum class Foot { Left = 0, Right = 1 };

inline constexpr Foot otherFoot(Foot f) { return f == Foot::Left ? Foot::Right : Foot::Left; }
inline constexpr int index(Foot f) { return static_cast<int>(f); }
/// +1 for the left foot, -1 for the right foot (the sign of its lateral offset from the mid-feet frame).
inline constexpr double lateralSign(Foot f) { return f == Foot::Left ? 1.0 : -1.0; }

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

/// Planar pose (x, y, yaw) of a frame in W.
struct PlanarPose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Eigen::Vector2d position() const { return {x, y}; }
  /// A point given in this frame, expressed in W.
  Eigen::Vector2d transform(const Eigen::Vector2d& p_F) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p_F.x() - s * p_F.y(), y + s * p_F.x() + c * p_F.y()};
  }
  /// A point given in W, expressed in this frame.
  Eigen::Vector2d inverseTransform(const Eigen::Vector2d& p_W) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = p_W.x() - x, dy = p_W.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
};

/// The frame midway between two feet, yaw the mean of the feet yaws (the planner's command frame).
inline PlanarPose midFeetFrame(const PlanarPose& left, const PlanarPose& right) {
  return {0.5 * (left.x + right.x), 0.5 * (left.y + right.y),
          wrapAngle(right.yaw + 0.5 * wrapAngle(left.yaw - right.yaw))};
}

}  // namespace telewalk::trajectory
