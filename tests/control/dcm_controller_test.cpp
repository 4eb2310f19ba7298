#include "control/dcm_controller.hpp"
#include "control/zmp_com_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace telewalk::control {
namespace {

trajectory::DcmState reference() {
  trajectory::DcmState r;
  r.dcm = {0.10, 0.02};
  r.dcm_velocity = {0.20, -0.10};
  return r;
}

TEST(DcmController, IsThePapersLawWithoutSaturation) {
  DcmController::Options o;
  o.kp = {1.5, 2.0};
  o.ki = {0.3, 0.7};
  o.saturate_zmp = false;
  const double dt = 0.01, w = std::sqrt(9.81 / 0.53);
  DcmController c(o, dt);
  c.reset({0, 0});
  const trajectory::DcmState r = reference();
  const Eigen::Vector2d xi(0.13, 0.00), e = xi - r.dcm;
  Eigen::Vector2d integral = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k) {
    const DcmControlOutput& u = c.compute(r, xi, w, nullptr);
    const Eigen::Vector2d expected = r.dcm - r.dcm_velocity / w + o.kp.cwiseProduct(e) + o.ki.cwiseProduct(integral);
    EXPECT_LT((u.zmp_W - expected).norm(), 1e-15);
    EXPECT_FALSE(u.saturated);
    integral += e * dt;
  }
}

TEST(DcmController, SaturatesOntoThePolygonAndStopsIntegrating) {
  DcmController::Options o;
  o.ki = {1.0, 1.0};
  o.integral_limit = 0.05;
  DcmController c(o, 0.01);
  c.reset({0, 0});
  trajectory::SupportPolygon poly;
  const trajectory::PlanarPose foot{0.0, 0.0, 0.0};
  poly.setFromFeet(trajectory::SoleBox::mirrored({-0.02, 0.05, -0.045, 0.05}), &foot, nullptr);
  trajectory::DcmState r;  // at rest at the origin
  const Eigen::Vector2d xi(0.10, 0.0);  // far ahead: the law asks for 0.18 m
  for (int k = 0; k < 100; ++k) {
    const DcmControlOutput& u = c.compute(r, xi, 4.3, &poly);
    EXPECT_TRUE(u.saturated);
    EXPECT_NEAR(u.zmp_W.x(), 0.05, 1e-12);
    EXPECT_LE(poly.violation(u.zmp_W), 1e-12);
  }
  EXPECT_EQ(c.integral().norm(), 0.0) << "no windup while saturated";
}

TEST(DcmController, IntegralIsClampedWithoutSaturation) {
  DcmController::Options o;
  o.ki = {1.0, 1.0};
  o.integral_limit = 0.002;
  o.saturate_zmp = false;
  DcmController c(o, 0.01);
  c.reset({0, 0});
  trajectory::DcmState r;
  for (int k = 0; k < 1000; ++k) c.compute(r, {0.01, -0.01}, 4.3, nullptr);
  EXPECT_NEAR(c.integral().x(), 0.002, 1e-15);
  EXPECT_NEAR(c.integral().y(), -0.002, 1e-15);
}

TEST(ZmpComController, IsChoisLawAndChecksTheGainConditions) {
  ZmpComController::Options o;
  const double w = std::sqrt(9.81 / 0.53);
  EXPECT_TRUE(o.check(w).empty());
  ZmpComController c(o);
  const Eigen::Vector2d zr(0.01, 0.02), z(0.0, 0.03), xr(0.1, 0.0), vr(0.2, 0.1), x(0.09, 0.01);
  const Eigen::Vector2d v = c.computeComVelocity(zr, z, xr, vr, x);
  EXPECT_LT((v - (vr - o.k_zmp.cwiseProduct(zr - z) + o.k_com.cwiseProduct(xr - x))).norm(), 1e-15);
  o.k_zmp.x() = w + 0.1;
  EXPECT_NE(o.check(w).find("k_zmp"), std::string::npos);
  o = {};
  o.k_com.y() = w - 0.1;
  EXPECT_NE(o.check(w).find("k_com"), std::string::npos);
}

}  // namespace
}  // namespace telewalk::control
