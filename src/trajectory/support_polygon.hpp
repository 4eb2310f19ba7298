#pragma once
/// @file support_polygon.hpp
/// Foot sole geometry and the support polygon (convex hull of the sole boxes in contact) as a
/// fixed-capacity polygon with half-plane form, built and queried without heap allocation.
#include "trajectory/walking_types.hpp"

#include <array>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::trajectory {

/// An axis-aligned rectangle in one sole frame (x forward, y left), metres.
struct SoleRect {
  double x_min = 0;  ///< m, back edge
  double x_max = 0;  ///< m, front edge
  double y_min = 0;  ///< m, right edge
  double y_max = 0;  ///< m, left edge
};

/// The rectangles of both feet, each in its own sole frame. The defaults are the iCub 2.5 sole for
/// robot-less unit tests; with a robot they come from its description ([contact] of the robot TOML).
struct SoleBox {
  SoleRect left{-0.068, 0.131, -0.045, 0.053};
  SoleRect right{-0.068, 0.131, -0.053, 0.045};

  /// Both feet from the left one, the right mirrored in y.
  static SoleBox mirrored(const SoleRect& left) { return {left, {left.x_min, left.x_max, -left.y_max, -left.y_min}}; }
  const SoleRect& of(Foot foot) const { return foot == Foot::Left ? left : right; }
  /// Corner `i` (0..3, counter-clockwise) of the rectangle of `foot`, in its sole frame.
  Eigen::Vector2d corner(Foot foot, int i) const;
};

/// A convex polygon of at most kMaxVertices vertices, counter-clockwise, with half planes
/// normal_i . p <= offset_i (normals of unit length, pointing out).
class SupportPolygon {
 public:
  static constexpr int kMaxVertices = 8;

  /// Convex hull of the boxes of the feet in contact (`left` / `right` null when not in contact).
  /// @pre at least one foot in contact.
  void setFromFeet(const SoleBox& box, const PlanarPose* left, const PlanarPose* right);

  int size() const { return size_; }
  const Eigen::Vector2d& vertex(int i) const { return vertices_[i]; }
  const Eigen::Vector2d& normal(int i) const { return normals_[i]; }
  double offset(int i) const { return offsets_[i]; }

  /// Largest normal_i . p - offset_i: <= 0 inside, the distance outside along the worst edge.
  double violation(const Eigen::Vector2d& p) const;
  bool contains(const Eigen::Vector2d& p, double tolerance = 1e-12) const { return violation(p) <= tolerance; }
  /// The closest point of the polygon to p (p itself when inside).
  Eigen::Vector2d project(const Eigen::Vector2d& p) const;

 private:
  std::array<Eigen::Vector2d, kMaxVertices> vertices_{};
  std::array<Eigen::Vector2d, kMaxVertices> normals_{};
  std::array<double, kMaxVertices> offsets_{};
  int size_ = 0;
};

}  // namespace telewalk::trajectory
