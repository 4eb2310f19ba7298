// The base estimator's cycle allocates nothing: with and without an IMU, and at stance changes.
#include <gtest/gtest.h>

#include "estimation/base_estimator.hpp"
#include "estimation/contact_detector.hpp"
#include "model/stance.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::estimation {
namespace {

TEST(BaseEstimatorAlloc, UpdateDoesNotAllocate) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  BaseEstimator e(robot, {});
  ContactDetector d({}, 300.0);
  io::RobotMeasurement m;
  m.joint_positions = robot.home_posture;
  m.joint_velocities = Eigen::VectorXd::Constant(robot.model.nJoints(), 0.01);
  e.reset(m.joint_positions, 0, Eigen::Isometry3d::Identity());
  d.reset(true, true);
  Eigen::Isometry3d plan[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  std::size_t allocations = 0;
  for (int k = 0; k < 200; ++k) {
    m.imu.valid = (k / 50) % 2 == 0;
    m.imu.time_s = 0.01 * k;
    m.imu.angular_velocity_B = Eigen::Vector3d(0.01, 0.0, 0.02);
    const double fz_left = (k / 25) % 2 ? 10.0 : 200.0, fz_right = (k / 25) % 2 ? 200.0 : 10.0;
    testing::AllocationCounter counter;
    d.update(fz_left, fz_right);
    const bool contact[2] = {d.inContact(0), d.inContact(1)};
    e.update(m, contact, plan, 0.01);
    allocations += counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(e.stanceSwitches(), 6);
}

}  // namespace
}  // namespace telewalk::estimation
