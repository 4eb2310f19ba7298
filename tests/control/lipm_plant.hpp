#pragma once
// A LIPM plant for closed-loop tests: x_dd = omega_p^2 (x - r), integrated exactly for a ZMP held
// over each period. The ZMP the plant realises is the commanded one projected onto the real feet
// (a ZMP cannot leave the support polygon).
#include "trajectory/support_polygon.hpp"
#include "trajectory/walking_trajectory.hpp"

#include <cmath>

namespace telewalk::control::testing {

struct LipmPlant {
  double omega = 0.0;  ///< the TRUE omega (may differ from the controller's)
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();

  void step(const Eigen::Vector2d& zmp_cmd, const trajectory::SupportPolygon& feet, double dt) {
    zmp = feet.project(zmp_cmd);
    const Eigen::Vector2d e = x - zmp;
    const double c = std::cosh(omega * dt), s = std::sinh(omega * dt);
    x = zmp + e * c + v / omega * s;
    v = e * omega * s + v * c;
  }
};

}  // namespace telewalk::control::testing
