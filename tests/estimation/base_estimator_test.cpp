// The base estimator against kinematic ground truth: it sees a foot roll the plan cannot, holds the
// stance sole where it was at a stance change, and falls back to the kinematics without an IMU.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "estimation/base_estimator.hpp"
#include "model/stance.hpp"

namespace telewalk::estimation {
namespace {

struct Fixture {
  model::RobotDescription robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  model::RobotData data{robot.model};
  Eigen::Isometry3d X_WB0;
  io::RobotMeasurement m;
  Eigen::Isometry3d plan[2];
  Fixture() {
    X_WB0 = model::basePoseFromFrame(robot.model, data, robot.home_posture, robot.frames.left_sole,
                                     Eigen::Isometry3d::Identity());
    plan[0] = Eigen::Isometry3d::Identity();
    plan[1] = model::framePose(robot.model, data, robot.frames.right_sole);
    m.joint_positions = robot.home_posture;
    m.joint_velocities = Eigen::VectorXd::Zero(robot.model.nJoints());
  }
  void imuAt(const Eigen::Isometry3d& X_WB, double t) {
    m.imu.valid = true;
    m.imu.time_s = t;
    m.imu.orientation_WB = Eigen::Quaterniond(X_WB.linear());
    m.imu.angular_velocity_B.setZero();
  }
};

TEST(BaseEstimator, SeesAFootRollThatThePlanCannot) {
  // The whole robot rolled by 3 deg about the left sole's origin (on its edge, say).
  Fixture f;
  const Eigen::Isometry3d roll(Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX()));
  const Eigen::Isometry3d X_true = roll * f.X_WB0;
  const bool contact[2] = {true, false};
  BaseEstimatorOptions imu_opt, plan_opt;
  plan_opt.source = BaseEstimatorOptions::Source::Plan;
  BaseEstimator imu(f.robot, imu_opt), plan(f.robot, plan_opt);
  for (BaseEstimator* e : {&imu, &plan}) e->reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  for (int k = 0; k < 5; ++k) {
    f.imuAt(X_true, 0.01 * k);
    imu.update(f.m, contact, f.plan, 0.01);
    plan.update(f.m, contact, f.plan, 0.01);
  }
  const double e_imu = (imu.basePose().translation() - X_true.translation()).norm();
  const double e_plan = (plan.basePose().translation() - X_true.translation()).norm();
  EXPECT_LT(e_imu, 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(imu.basePose().linear().transpose() * X_true.linear()).angle(), 1e-9);
  EXPECT_GT(e_plan, 0.02);  // 3 deg at the pelvis height
}

TEST(BaseEstimator, HoldsTheNewStanceSoleWhereItWasAtTheSwitch) {
  Fixture f;
  BaseEstimator e(f.robot, {});
  e.reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  const bool both[2] = {true, true}, right[2] = {false, true}, left[2] = {true, false};
  f.imuAt(f.X_WB0, 0);
  e.update(f.m, both, f.plan, 0.01);
  EXPECT_EQ(e.stance(), 0);
  EXPECT_LT((e.basePose().translation() - f.X_WB0.translation()).norm(), 1e-9);
  // Left lifts: the right sole becomes the stance, anchored where the estimate has it.
  e.update(f.m, right, f.plan, 0.01);
  EXPECT_EQ(e.stance(), 1);
  EXPECT_EQ(e.stanceSwitches(), 1);
  const Eigen::Vector3d p_right = f.plan[1].translation();
  // The left leg swings (hip pitch): the base stays, since the right sole holds it.
  f.m.joint_positions[f.robot.model.jointIndex("l_hip_pitch")] += 0.3;
  e.update(f.m, right, f.plan, 0.01);
  EXPECT_LT((e.basePose().translation() - f.X_WB0.translation()).norm(), 1e-9);
  EXPECT_LT((model::framePose(f.robot.model, e.data(), f.robot.frames.right_sole).translation() - p_right).norm(), 1e-9);
  // Double support again: the right stays the stance foot; then the right lifts.
  e.update(f.m, both, f.plan, 0.01);
  EXPECT_EQ(e.stance(), 1);
  e.update(f.m, left, f.plan, 0.01);
  EXPECT_EQ(e.stance(), 0);
  EXPECT_EQ(e.stanceSwitches(), 2);
}

TEST(BaseEstimator, InDoubleSupportTheLoadedFootHoldsTheBase) {
  // Both feet down. The left carries 300 N, the right 100 N: the left holds the base, so a right-leg
  // motion (a right foot sliding, as the kinematics see it) leaves the base where it was. Then the load
  // passes to the right (50 N / 350 N, below anchor_load_share on the left): the right holds it, a
  // left-leg motion leaves it. With anchor_load_share = 0 the left foot holds it throughout (and the
  // base moves with the left leg). The
  // controller's stance foot stays the left in both (neither foot left the ground).
  Fixture f;
  BaseEstimatorOptions share, none;
  none.anchor_load_share = 0;
  BaseEstimator e(f.robot, share), e0(f.robot, none);
  const bool both[2] = {true, true};
  f.m.left_foot_wrench.setZero();
  f.m.right_foot_wrench.setZero();
  f.m.left_foot_wrench[2] = 300;
  f.m.right_foot_wrench[2] = 100;
  f.imuAt(f.X_WB0, 0);
  for (BaseEstimator* x : {&e, &e0}) {
    x->reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
    x->update(f.m, both, f.plan, 0.01);
  }
  f.m.joint_positions[f.robot.model.jointIndex("r_hip_roll")] += 0.02;
  f.imuAt(f.X_WB0, 0.01);
  for (BaseEstimator* x : {&e, &e0}) x->update(f.m, both, f.plan, 0.01);
  EXPECT_LT((e.basePose().translation() - f.X_WB0.translation()).norm(), 1e-9);
  const Eigen::Vector3d p_right = model::framePose(f.robot.model, e.data(), f.robot.frames.right_sole).translation();
  f.m.left_foot_wrench[2] = 50;
  f.m.right_foot_wrench[2] = 350;
  f.imuAt(f.X_WB0, 0.02);
  for (BaseEstimator* x : {&e, &e0}) x->update(f.m, both, f.plan, 0.01);  // the anchor passes to the right
  f.m.joint_positions[f.robot.model.jointIndex("l_hip_roll")] += 0.02;
  f.imuAt(f.X_WB0, 0.03);
  for (BaseEstimator* x : {&e, &e0}) x->update(f.m, both, f.plan, 0.01);
  EXPECT_LT((model::framePose(f.robot.model, e.data(), f.robot.frames.right_sole).translation() - p_right).norm(), 1e-9);
  EXPECT_LT((e.basePose().translation() - f.X_WB0.translation()).norm(), 1e-9);  // the left leg moved, not the right
  EXPECT_GT((e0.basePose().translation() - f.X_WB0.translation()).norm(), 1e-3);  // held by the left, it moved
  EXPECT_LT((model::framePose(f.robot.model, e0.data(), f.robot.frames.left_sole).translation()).norm(), 1e-9);
  EXPECT_EQ(e.stance(), 0);
  EXPECT_EQ(e.stanceSwitches(), 0);
}

TEST(BaseEstimator, VelocityFromTheStanceSoleAtRestAndTheGyroscope) {
  // Joint velocities that only tilt the body over a fixed left sole: with the IMU's angular velocity
  // consistent, the base velocity is that of the kinematics.
  Fixture f;
  BaseEstimator with_imu(f.robot, {}), without(f.robot, {});
  for (BaseEstimator* e : {&with_imu, &without}) e->reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  const bool contact[2] = {true, false};
  f.m.joint_velocities[f.robot.model.jointIndex("l_ankle_pitch")] = 0.2;
  without.update(f.m, contact, f.plan, 0.01);  // no IMU: the 6-D kinematic solve
  const Eigen::Vector3d omega_W = without.velocity().segment<3>(3);
  f.imuAt(without.basePose(), 0.0);
  f.m.imu.angular_velocity_B = without.basePose().linear().transpose() * omega_W;
  with_imu.update(f.m, contact, f.plan, 0.01);
  EXPECT_GT(omega_W.norm(), 0.1);
  EXPECT_LT((with_imu.velocity().head<6>() - without.velocity().head<6>()).norm(), 1e-9);
}

TEST(BaseEstimator, NonFiniteImuFallsBackToTheKinematics) {
  Fixture f;
  BaseEstimator e(f.robot, {});
  e.reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  const bool contact[2] = {true, true};
  f.imuAt(f.X_WB0, 0);
  f.m.imu.orientation_WB.coeffs()[0] = std::numeric_limits<double>::quiet_NaN();
  e.update(f.m, contact, f.plan, 0.01);
  EXPECT_TRUE(e.basePose().matrix().allFinite());
  EXPECT_TRUE(e.velocity().allFinite());
  EXPECT_LT((e.basePose().translation() - f.X_WB0.translation()).norm(), 1e-9);
}


// The complementary filter with a biased, noisy IMU (issue 29: untested before). A robot standing still
// on its left sole; the IMU's gyroscope and orientation both lie. Per cycle the filter integrates the
// gyroscope and then moves a share k = gain dt of the way to the IMU's orientation, so for small angles
// the error obeys e+ = (1 - k)(e + b dt + n_gyro dt) + k n_imu:
//  - a constant gyroscope bias b leaves the steady error (1 - k) b dt / k (here 0.04 b s), where the
//    gyroscope alone (gain 0) drifts by b t;
//  - white orientation noise of deviation sigma comes out with deviation sqrt(k / (2 - k)) sigma (1/3).
double orientationError(const Eigen::Matrix3d& R_true, const Eigen::Matrix3d& R_est, Eigen::Vector3d* axis = nullptr) {
  const Eigen::AngleAxisd e(R_true.transpose() * R_est);
  if (axis) *axis = e.angle() * e.axis();
  return e.angle();
}

TEST(BaseEstimator, AGyroscopeBiasLeavesTheFiltersSteadyErrorAndNoDrift) {
  Fixture f;
  const double dt = 0.01;
  const Eigen::Vector3d bias(0.02, -0.015, 0.01);  // rad/s, in B (MEMS gyroscopes: 0.01-0.05 rad/s)
  BaseEstimatorOptions filtered_opt, gyro_only_opt;
  gyro_only_opt.orientation_gain = 0.0;
  BaseEstimator filtered(f.robot, filtered_opt), gyro_only(f.robot, gyro_only_opt);
  for (BaseEstimator* e : {&filtered, &gyro_only}) e->reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  const bool contact[2] = {true, false};
  const int cycles = 1000;  // 10 s
  for (int k = 0; k < cycles; ++k) {
    f.imuAt(f.X_WB0, dt * k);
    f.m.imu.angular_velocity_B = bias;
    filtered.update(f.m, contact, f.plan, dt);
    gyro_only.update(f.m, contact, f.plan, dt);
  }
  const double k = filtered_opt.orientation_gain * dt;
  const Eigen::Vector3d expected = (1 - k) * bias * dt / k;
  Eigen::Vector3d e;
  orientationError(f.X_WB0.linear(), filtered.basePose().linear(), &e);
  EXPECT_LT((e - expected).norm(), 0.02 * expected.norm()) << e.transpose() << " vs " << expected.transpose();
  // The gyroscope alone drifts by the bias times the time after its first sample (9.99 s).
  const double drift = orientationError(f.X_WB0.linear(), gyro_only.basePose().linear());
  EXPECT_NEAR(drift, bias.norm() * dt * (cycles - 1), 0.02 * bias.norm() * dt * cycles);
  // The position follows from the held sole through the legs: a tilt of e about the sole moves the base
  // by about |e| times its height over the sole; the filtered estimate stays within that.
  const double base_height = f.X_WB0.translation().z();
  EXPECT_LT((filtered.basePose().translation() - f.X_WB0.translation()).norm(), 1.5 * e.norm() * base_height + 1e-9);
}

TEST(BaseEstimator, TheFilterAttenuatesOrientationNoiseAsAFirstOrderLowPass) {
  Fixture f;
  const double dt = 0.01, sigma = 1.0 * M_PI / 180;  // per axis, 1 deg
  std::mt19937 rng(29);
  std::normal_distribution<double> noise(0.0, sigma), gyro_noise(0.0, 0.005);
  BaseEstimator e(f.robot, {});
  e.reset(f.m.joint_positions, 0, Eigen::Isometry3d::Identity());
  const bool contact[2] = {true, false};
  double raw_sq = 0, filtered_sq = 0;
  const int settle = 200, cycles = 4000;
  for (int c = 0; c < cycles; ++c) {
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    f.imuAt(f.X_WB0, dt * c);
    f.m.imu.orientation_WB = Eigen::Quaterniond(f.X_WB0.linear() * Eigen::AngleAxisd(n.norm(), n.normalized()));
    f.m.imu.angular_velocity_B = Eigen::Vector3d(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
    e.update(f.m, contact, f.plan, dt);
    if (c < settle) continue;
    raw_sq += n.squaredNorm();
    const double err = orientationError(f.X_WB0.linear(), e.basePose().linear());
    filtered_sq += err * err;
  }
  const double k = BaseEstimatorOptions{}.orientation_gain * dt;
  const double ratio = std::sqrt(filtered_sq / raw_sq), expected = std::sqrt(k / (2 - k));
  // 3800 correlated samples (time constant 1/k = 5 cycles): the ratio is known to about 4 %; the bound
  // is 15 %. The gyroscope's noise (0.005 rad/s) adds 0.2 % to it.
  EXPECT_NEAR(ratio, expected, 0.15 * expected) << "filtered/raw RMS " << ratio;
  EXPECT_TRUE(e.basePose().matrix().allFinite());
}

}  // namespace
}  // namespace telewalk::estimation
