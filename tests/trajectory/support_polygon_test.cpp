// The support polygon from each foot's own sole rectangle: corners counter-clockwise in the sole frame,
// an asymmetric right foot is not a mirror of the left, and the hull of both feet holds every corner.
#include <gtest/gtest.h>

#include "trajectory/support_polygon.hpp"

namespace telewalk::trajectory {
namespace {

TEST(SupportPolygon, EachFootUsesItsOwnRectangle) {
  SoleBox box;
  box.left = {-0.08, 0.15, -0.05, 0.05};
  box.right = {-0.06, 0.10, -0.03, 0.07};  // deliberately not the left mirrored
  for (Foot f : {Foot::Left, Foot::Right}) {
    const SoleRect& r = box.of(f);
    EXPECT_EQ(box.corner(f, 0), Eigen::Vector2d(r.x_min, r.y_min));
    EXPECT_EQ(box.corner(f, 2), Eigen::Vector2d(r.x_max, r.y_max));
    double area2 = 0;  // shoelace: positive when counter-clockwise
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = box.corner(f, i), b = box.corner(f, (i + 1) % 4);
      area2 += a.x() * b.y() - a.y() * b.x();
    }
    EXPECT_NEAR(0.5 * area2, (r.x_max - r.x_min) * (r.y_max - r.y_min), 1e-15);
  }
  const PlanarPose left{0.0, 0.1, 0.0}, right{0.05, -0.1, 0.3};
  SupportPolygon poly;
  poly.setFromFeet(box, nullptr, &right);
  EXPECT_EQ(poly.size(), 4);
  EXPECT_TRUE(poly.contains(right.transform({0.099, 0.069})));
  EXPECT_FALSE(poly.contains(right.transform({0.099, -0.04})));  // inside the mirrored left, not this foot
  poly.setFromFeet(box, &left, &right);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(poly.contains(left.transform(box.corner(Foot::Left, i)), 1e-12));
    EXPECT_TRUE(poly.contains(right.transform(box.corner(Foot::Right, i)), 1e-12));
  }
  const SoleBox m = SoleBox::mirrored(box.left);
  EXPECT_EQ(m.right.y_min, -box.left.y_max);
  EXPECT_EQ(m.right.y_max, -box.left.y_min);
}

}  // namespace
}  // namespace telewalk::trajectory
