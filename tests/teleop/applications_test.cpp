// The treadmill and VR applications and the operator sources.
#include <gtest/gtest.h>

#include <atomic>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <zmq.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "teleop/operator_source.hpp"
#include "teleop/treadmill_app.hpp"
#include "teleop/vr_retargeting.hpp"

namespace telewalk::teleop {
namespace {

TEST(Treadmill, EquationOneWithDeadZonesScaleAndSaturation) {
  TreadmillOptions o;
  TreadmillApp app(o);
  app.align(0.0, 0.0);
  // Straight ahead at 0.1 m/s: goal = 2.0 * 0.1 m forward.
  auto g = app.update(0.1, 0.0, 0.0);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->x(), 0.2, 1e-12);
  EXPECT_NEAR(g->y(), 0.0, 1e-12);
  // Heading error of 0.5 rad to the left.
  g = app.update(0.1, 0.1, -0.4 + 0.0);
  ASSERT_TRUE(g);
  EXPECT_NEAR(std::atan2(g->y(), g->x()), 0.5, 1e-12);
  // Inside the angle dead zone: straight.
  g = app.update(0.1, 0.13, 0.1);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->y(), 0.0, 1e-12);
  // The human walks faster than the robot: saturated.
  g = app.update(1.2, 0.13, 0.13);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->norm(), o.goal_scale_s * o.max_robot_speed_mps, 1e-12);
  // Below the speed dead zone and aligned: stand.
  g = app.update(0.01, 0.13, 0.13);
  ASSERT_TRUE(g);
  EXPECT_LT(g->norm(), 1e-12);
}

TEST(Treadmill, RejectsYawJumps) {
  TreadmillApp app({});
  app.align(0.0, 0.0);
  ASSERT_TRUE(app.update(0.1, 0.05, 0.0));
  EXPECT_FALSE(app.update(0.1, 0.5, 0.0));  // 0.45 rad in one sample: a glitch
  EXPECT_EQ(app.rejectedJumps(), 1);
  EXPECT_TRUE(app.update(0.1, 0.1, 0.0));   // back to plausible values
}

TEST(Treadmill, AlignsTheYawZeros) {
  TreadmillApp app({});
  app.align(1.0, -0.5);  // operator faces 1.0 rad on the treadmill while the robot faces -0.5 rad
  auto g = app.update(0.1, 1.0, -0.5);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->y(), 0.0, 1e-12);
}

TEST(MinJerk, ReachesTheTargetAtRestInTime) {
  MinJerkFilter3 f(0.1);
  f.reset(Eigen::Vector3d::Zero());
  f.setTarget(Eigen::Vector3d(0.1, -0.2, 0.3));
  Eigen::Vector3d prev = f.position(), p;
  double max_step = 0;
  for (int k = 0; k < 10; ++k) {
    p = f.step(0.01);
    max_step = std::max(max_step, (p - prev).norm());
    prev = p;
  }
  EXPECT_LT((p - Eigen::Vector3d(0.1, -0.2, 0.3)).norm(), 1e-12);
  // Smooth: no step larger than the min-jerk peak velocity (1.875 h / T) times dt, plus margin.
  EXPECT_LT(max_step, 1.9 * Eigen::Vector3d(0.1, -0.2, 0.3).norm() / 0.1 * 0.01);
}

TEST(Vr, RetargetsHandsScaledInTheRecentredFrame) {
  VrOptions o;
  o.smoothing_time_s = 0.01;
  VrRetargeting vr(o);
  VrSample rest;
  rest.V_T_head.translation() << 0, 0, 1.7;
  rest.V_T_left.translation() << 0.3, 0.2, 1.2;
  rest.V_T_right.translation() << 0.3, -0.2, 1.2;
  vr.setRest(rest);
  // The operator moves the left hand 10 cm forward: the robot's hand moves scale * 10 cm forward.
  VrSample s = rest;
  s.V_T_left.translation().x() += 0.10;
  RobotHandTargets h;
  for (int k = 0; k < 5; ++k) h = vr.update(s, 0.01);
  EXPECT_NEAR(h.H_T_left.translation().x(), o.left_hand_home_H.x() + o.scale * 0.10, 1e-9);
  EXPECT_NEAR(h.H_T_right.translation().x(), o.right_hand_home_H.x(), 1e-9);
  // The operator turns 90 degrees and reaches forward in the new direction: after re-centring, that
  // is still "forward" for the robot.
  VrSample turned = rest;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turned.user_yaw_rad = M_PI / 2;
  turned.V_T_head.linear() = Rz;
  turned.V_T_left.translation() = rest.V_T_head.translation() + Rz * (rest.V_T_left.translation() - rest.V_T_head.translation() + Eigen::Vector3d(0.1, 0, 0));
  turned.V_T_right.translation() = rest.V_T_head.translation() + Rz * (rest.V_T_right.translation() - rest.V_T_head.translation());
  for (int k = 0; k < 5; ++k) h = vr.update(turned, 0.01);
  EXPECT_NEAR(vr.retargetingYaw(), M_PI / 2, 1e-12);
  EXPECT_NEAR(h.H_T_left.translation().x(), o.left_hand_home_H.x() + o.scale * 0.10, 1e-9);
  EXPECT_NEAR(h.H_T_left.translation().y(), o.left_hand_home_H.y(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(h.neck.toRotationMatrix()).angle(), 1e-9);  // looking straight ahead in R
}

TEST(Vr, CalibrationSetsTheScaleFromTheArmSpan) {
  VrOptions o;
  o.robot_arm_span_m = 0.8;
  VrRetargeting vr(o);
  vr.calibrate(1.6);
  EXPECT_NEAR(vr.scale(), 0.5, 1e-12);
  EXPECT_THROW(vr.calibrate(0.0), std::invalid_argument);
  EXPECT_THROW(vr.calibrate(std::nan("")), std::invalid_argument);
}

TEST(OperatorSources, ScriptedIsDeterministicAndRecordedRoundTrips) {
  ScriptedOperatorOptions o;
  o.walk_s = 2;
  o.turn_s = 1;
  o.second_walk_s = 1;
  ScriptedOperator a(o), b(o);
  std::vector<OperatorSample> samples;
  OperatorSample sa, sb;
  while (a.next(sa)) {
    ASSERT_TRUE(b.next(sb));
    ASSERT_EQ(sa.user_speed_mps, sb.user_speed_mps);
    samples.push_back(sa);
  }
  EXPECT_NEAR(static_cast<double>(samples.size()), o.duration() * o.rate_hz, 2);
  double vmax = 0;
  for (const auto& s : samples) vmax = std::max(vmax, s.user_speed_mps);
  EXPECT_GT(vmax, 0.1);
  EXPECT_NEAR(samples.back().user_yaw_rad, M_PI / 2, 0.01);
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_session_test_" + std::to_string(::getpid()) + ".csv");
  RecordedSession::write(path, samples);
  RecordedSession r(path);
  OperatorSample s;
  std::size_t n = 0;
  while (r.next(s)) {
    EXPECT_NEAR(s.user_speed_mps, samples[n].user_speed_mps, 1e-12);
    EXPECT_LT((s.vr.V_T_left.matrix() - samples[n].vr.V_T_left.matrix()).norm(), 1e-9);
    ++n;
  }
  EXPECT_EQ(n, samples.size());
  EXPECT_NEAR(r.rateHz(), o.rate_hz, 0.5);
  std::ofstream(path) << "header\n0,1,2\n";
  EXPECT_THROW(RecordedSession bad(path), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(OperatorSources, LiveSourceReadsABridgesRowsAndSkipsMalformedOnes) {
  zmq::context_t ctx(1);
  zmq::socket_t bridge(ctx, zmq::socket_type::pub);
  bridge.set(zmq::sockopt::linger, 0);
  bridge.bind("tcp://127.0.0.1:*");
  LiveSource live(bridge.get(zmq::sockopt::last_endpoint), 60.0, 0.5);
  const std::string good = "1.5,0.1,0.2,0,0,1.7,1,0,0,0,0.3,0.2,1.2,1,0,0,0,0.3,-0.2,1.2,1,0,0,0,0";
  // PUB drops what it sends before the subscriber is connected: send until the source has a row
  // (up to 30 s: a count of sends, not a wall-clock window, which a loaded machine could outlast).
  std::atomic<bool> received{false};
  std::thread sender([&] {
    for (int i = 0; i < 3000 && !received.load(); ++i) {
      bridge.send(zmq::str_buffer("garbage,row"), zmq::send_flags::dontwait);
      bridge.send(zmq::buffer(good), zmq::send_flags::dontwait);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  OperatorSample s;
  bool got = false;
  for (int tries = 0; tries < 60 && !got; ++tries) got = live.next(s);  // next() gives up after 0.5 s quiet
  received = true;
  sender.join();
  ASSERT_TRUE(got);
  EXPECT_DOUBLE_EQ(s.t_s, 1.5);
  EXPECT_DOUBLE_EQ(s.user_speed_mps, 0.1);
  EXPECT_NEAR(s.vr.V_T_left.translation().z(), 1.2, 1e-12);
  // After the bridge goes quiet the source ends (within its timeout) instead of blocking forever.
  while (live.next(s)) {
  }
  EXPECT_GT(live.malformed(), 0);  // the garbage rows sent after the connection were skipped
}

}  // namespace
}  // namespace telewalk::teleop
