#include "trajectory/support_polygon.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

namespace telewalk::trajectory {

Eigen::Vector2d SoleBox::corner(Foot foot, int i) const {
  // (back, right), (front, right), (front, left), (back, left): counter-clockwise.
  static constexpr int kx[4] = {0, 1, 1, 0};
  static constexpr int ky[4] = {0, 0, 1, 1};
  const SoleRect& r = of(foot);
  return {kx[i] ? r.x_max : r.x_min, ky[i] ? r.y_max : r.y_min};
}

namespace {
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

void SupportPolygon::setFromFeet(const SoleBox& box, const PlanarPose* left, const PlanarPose* right) {
  assert(left || right);
  std::array<Eigen::Vector2d, kMaxVertices> pts;
  int n = 0;
  if (left)
    for (int i = 0; i < 4; ++i) pts[n++] = left->transform(box.corner(Foot::Left, i));
  if (right)
    for (int i = 0; i < 4; ++i) pts[n++] = right->transform(box.corner(Foot::Right, i));
  // Andrew's monotone chain on at most 8 points.
  // Insertion sort by (x, y): n <= 8.
  for (int i = 1; i < n; ++i) {
    const Eigen::Vector2d key = pts[i];
    int j = i - 1;
    while (j >= 0 && (pts[j].x() > key.x() || (pts[j].x() == key.x() && pts[j].y() > key.y()))) {
      pts[j + 1] = pts[j];
      --j;
    }
    pts[j + 1] = key;
  }
  std::array<Eigen::Vector2d, 2 * kMaxVertices> hull;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-15) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-15) --k;
    hull[k++] = pts[i];
  }
  size_ = std::min(k - 1, kMaxVertices);
  for (int i = 0; i < size_; ++i) {
    vertices_[i] = hull[i];
    const Eigen::Vector2d e = hull[i + 1] - hull[i];
    normals_[i] = Eigen::Vector2d(e.y(), -e.x()).normalized();
    offsets_[i] = normals_[i].dot(hull[i]);
  }
}

double SupportPolygon::violation(const Eigen::Vector2d& p) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i) worst = std::max(worst, normals_[i].dot(p) - offsets_[i]);
  return worst;
}

Eigen::Vector2d SupportPolygon::project(const Eigen::Vector2d& p) const {
  if (violation(p) <= 0.0) return p;
  Eigen::Vector2d best = p;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i) {
    const Eigen::Vector2d& a = vertices_[i];
    const Eigen::Vector2d& b = vertices_[(i + 1) % size_];
    const Eigen::Vector2d ab = b - a;
    const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = a + s * ab;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

}  // namespace telewalk::trajectory
