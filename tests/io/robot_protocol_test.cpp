// The robot protocol: the byte layout documented in io/robot_protocol.hpp, every refusal reason, and
// the two ends over loopback (loss detection, garbage, a peer of another version).
#include "io/robot_protocol.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <zmq.hpp>

#include "io/crc32.hpp"
#include "io/robot_link.hpp"
#include "../support/free_port.hpp"
#include "../support/tcp_capture.hpp"

namespace telewalk::io {
namespace {

constexpr int kN = 5;

RobotMeasurement sample() {
  RobotMeasurement m;
  m.time_s = 1.25;
  m.joint_positions = Eigen::VectorXd::LinSpaced(kN, -0.5, 0.5);
  m.joint_velocities = Eigen::VectorXd::LinSpaced(kN, 1, 2);
  m.left_foot_wrench << 1, 2, 300, 0.1, 0.2, 0.3;
  m.right_foot_wrench << -1, -2, 100, -0.1, -0.2, -0.3;
  m.has_ground_truth = true;
  m.true_X_WB.translation() << 0.1, -0.2, 0.6;
  m.true_X_WB.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}

RobotMeasurement buffer() {
  RobotMeasurement m;
  m.joint_positions = Eigen::VectorXd::Zero(kN);
  m.joint_velocities = Eigen::VectorXd::Zero(kN);
  return m;
}

void rewriteCrc(std::vector<std::uint8_t>& b) {
  const std::uint32_t c = crc32(b.data(), b.size() - 4);
  std::memcpy(b.data() + b.size() - 4, &c, 4);
}

TEST(RobotProtocol, MeasurementLayoutAndRoundTrip) {
  const RobotMeasurement m = sample();
  MeasurementHeader h;
  h.sequence = 42;
  h.timestamp_ns = 123456789;
  h.flags = kFlagGroundTruth | kFlagImu;
  h.late_references = 77;
  RobotMeasurement mi = m;
  mi.imu.valid = true;
  mi.imu.time_s = 1.24;
  mi.imu.angular_velocity_B << 0.1, 0.2, 0.3;
  mi.imu.specific_force_B << 0, 0, 9.81;
  std::vector<std::uint8_t> b;
  encodeMeasurement(mi, h, b);
  ASSERT_EQ(b.size(), kMeasurementSize(kN));
  EXPECT_EQ(b.size(), 292u + 16u * kN);
  EXPECT_EQ(std::memcmp(b.data(), "TWRP", 4), 0);
  std::uint16_t version, type;
  std::uint32_t size, n;
  std::memcpy(&version, b.data() + 4, 2);
  std::memcpy(&type, b.data() + 6, 2);
  std::memcpy(&size, b.data() + 8, 4);
  std::memcpy(&n, b.data() + 12, 4);
  EXPECT_EQ(version, kRobotProtocolVersion);
  EXPECT_EQ(type, 1);
  EXPECT_EQ(size, b.size());
  EXPECT_EQ(n, static_cast<std::uint32_t>(kN));
  double q0, fz_left;  // documented offsets: joint positions at 48, left wrench at 48 + 16 n
  std::memcpy(&q0, b.data() + 48, 8);
  std::memcpy(&fz_left, b.data() + 48 + 16 * kN + 16, 8);
  EXPECT_EQ(q0, -0.5);
  EXPECT_EQ(fz_left, 300);
  std::uint32_t late = 0;  // version 2: the robot's late-reference count at offset 44
  std::memcpy(&late, b.data() + 44, 4);
  EXPECT_EQ(late, 77u);

  RobotMeasurement out = buffer();
  MeasurementHeader oh;
  ASSERT_EQ(decodeMeasurement(b.data(), b.size(), kN, out, oh), ProtocolError::None);
  EXPECT_EQ(oh.sequence, 42u);
  EXPECT_EQ(oh.timestamp_ns, 123456789);
  EXPECT_EQ(oh.flags, kFlagGroundTruth | kFlagImu);
  EXPECT_EQ(oh.late_references, 77u);
  EXPECT_EQ(out.time_s, 1.25);
  EXPECT_TRUE(out.joint_positions.isApprox(m.joint_positions));
  EXPECT_TRUE(out.joint_velocities.isApprox(m.joint_velocities));
  EXPECT_TRUE(out.left_foot_wrench.isApprox(m.left_foot_wrench));
  EXPECT_TRUE(out.right_foot_wrench.isApprox(m.right_foot_wrench));
  EXPECT_TRUE(out.has_ground_truth);
  EXPECT_TRUE(out.true_X_WB.isApprox(m.true_X_WB, 1e-12));
  EXPECT_TRUE(out.imu.valid);
  EXPECT_EQ(out.imu.time_s, 1.24);
  EXPECT_TRUE(out.imu.specific_force_B.isApprox(mi.imu.specific_force_B));
  EXPECT_TRUE(out.imu.angular_velocity_B.isApprox(mi.imu.angular_velocity_B));
}

TEST(RobotProtocol, ReferencesRoundTrip) {
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(kN, 0.1, 0.9);
  ReferenceHeader h;
  h.measurement_sequence = 7;
  h.timestamp_ns = 99;
  h.measurement_timestamp_ns = 55;
  std::vector<std::uint8_t> b;
  encodeReferences(q, h, b);
  ASSERT_EQ(b.size(), kReferenceSize(kN));
  Eigen::VectorXd out = Eigen::VectorXd::Zero(kN);
  ReferenceHeader oh;
  ASSERT_EQ(decodeReferences(b.data(), b.size(), kN, out, oh), ProtocolError::None);
  EXPECT_TRUE(out.isApprox(q));
  EXPECT_EQ(oh.measurement_sequence, 7u);
  EXPECT_EQ(oh.measurement_timestamp_ns, 55);
}

TEST(RobotProtocol, EveryCorruptionIsRefusedAndLeavesTheOutputUntouched) {
  std::vector<std::uint8_t> good;
  encodeMeasurement(sample(), MeasurementHeader{}, good);
  auto expect = [&](std::vector<std::uint8_t> b, ProtocolError e, int n = kN) {
    RobotMeasurement out = buffer();
    out.time_s = -7;
    MeasurementHeader h;
    EXPECT_EQ(decodeMeasurement(b.data(), b.size(), n, out, h), e) << toString(e);
    EXPECT_EQ(out.time_s, -7);
    EXPECT_TRUE(out.joint_positions.isZero());
  };
  {
    auto b = good;
    b[0] = 'X';
    expect(b, ProtocolError::Magic);
  }
  {
    auto b = good;
    b[4] = static_cast<std::uint8_t>(kRobotProtocolVersion + 1);  // a version this build does not speak
    rewriteCrc(b);
    expect(b, ProtocolError::Version);
  }
  {
    auto b = good;
    b[6] = 2;  // a reference message where a measurement is expected
    rewriteCrc(b);
    expect(b, ProtocolError::Type);
  }
  expect(good, ProtocolError::JointCount, kN + 1);
  {
    auto b = good;
    b.resize(b.size() - 8);
    expect(b, ProtocolError::Size);
  }
  expect(std::vector<std::uint8_t>(10, 0), ProtocolError::Size);
  {
    auto b = good;
    b[60] ^= 0x01;  // one flipped bit in a joint position
    expect(b, ProtocolError::Checksum);
  }
  {
    auto b = good;
    const double nan = std::nan("");
    std::memcpy(b.data() + 48 + 8, &nan, 8);
    rewriteCrc(b);
    expect(b, ProtocolError::NonFinite);
  }
  {
    auto b = good;
    const double inf = INFINITY;
    std::memcpy(b.data() + 32, &inf, 8);  // robot time
    rewriteCrc(b);
    expect(b, ProtocolError::NonFinite);
  }
}

TEST(RobotProtocol, TheChecksumIsZlibsCrc32) {
  const char* check = "123456789";  // the standard check value of CRC-32/IEEE
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926u);
}

TEST(RobotProtocol, ReferenceAddressIsPortPlusOne) {
  EXPECT_EQ(referenceAddress("tcp://127.0.0.1:6000"), "tcp://127.0.0.1:6001");
  EXPECT_EQ(referenceAddress("tcp://robot.local:7"), "tcp://robot.local:8");
  EXPECT_THROW(referenceAddress("ipc:///tmp/x"), std::invalid_argument);
  EXPECT_THROW(referenceAddress("tcp://host:*"), std::invalid_argument);
  EXPECT_THROW(referenceAddress("tcp://host:65535"), std::invalid_argument);
}

double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

TEST(RobotLink, ControllerAndRobotOverLoopbackAndTheRobotsLoss) {
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1, free now
  RobotServerLink server(address, kN);
  RemoteRobotOptions o;
  o.address = address;
  o.n_joints = kN;
  o.connect_timeout_s = 5;
  RemoteRobot robot(o);
  RobotMeasurement m = buffer();
  // The robot publishes until the subscription is up (PUB/SUB drops what precedes it).
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    RobotMeasurement s = sample();
    MeasurementHeader h;
    h.flags = kFlagGroundTruth;
    for (int k = 0; k < 300 && !stop; ++k) {
      s.time_s = 0.01 * k;
      server.publish(s, h);
      if (server.waitForReferences(h.sequence, 0.01)) break;
    }
  });
  ASSERT_TRUE(robot.read(m));
  EXPECT_TRUE(robot.connected());
  EXPECT_TRUE(m.joint_positions.isApprox(sample().joint_positions));
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(kN, 0.25);
  // Keep answering until the robot saw an answer (its subscription may lag the first ones).
  bool answered = false;
  for (int k = 0; k < 200 && !answered; ++k) {
    robot.writePositionReferences(q);
    answered = server.stats().accepted > 0;
    if (!answered && !robot.read(m)) break;
  }
  stop = true;
  publisher.join();
  ASSERT_GT(server.stats().accepted, 0);
  EXPECT_TRUE(server.references().isApprox(q));
  // Refused: wrong size, NaN.
  EXPECT_FALSE(robot.writePositionReferences(Eigen::VectorXd::Zero(kN + 1)));
  EXPECT_FALSE(robot.writePositionReferences(Eigen::VectorXd::Constant(kN, std::nan(""))));
  // The robot falls silent: read() gives up after loss_timeout_s, not later.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(robot.read(m));
  const double waited = seconds(std::chrono::steady_clock::now() - t0);
  EXPECT_TRUE(robot.lost());
  EXPECT_EQ(robot.losses(), 1);
  EXPECT_GE(waited, o.loss_timeout_s * 0.99);
  // Once connected the loss timeout (0.08 s) applies, not the connect timeout (5 s): a bound between the
  // two tells them apart on any load, where "< 0.2 s" failed on a loaded machine (issue 29).
  EXPECT_LT(waited, o.connect_timeout_s);
}

// A robot's measurement publisher played by the test (raw PUB socket, bound at a free loopback
// address) and the controller's RemoteRobot subscribed to it.
struct RawRobotAndController {
  explicit RawRobotAndController(double loss_timeout_s = RemoteRobotOptions{}.loss_timeout_s)
      : address(testing::freeLoopbackAddress()), robot(options(address, loss_timeout_s)) {}
  static RemoteRobotOptions options(const std::string& address, double loss_timeout_s) {
    RemoteRobotOptions o;
    o.address = address;
    o.n_joints = kN;
    o.connect_timeout_s = 0.5;
    o.loss_timeout_s = loss_timeout_s;
    return o;
  }
  std::string address;
  zmq::context_t ctx{1};
  zmq::socket_t pub = bound(ctx, address);
  RemoteRobot robot;
  static zmq::socket_t bound(zmq::context_t& ctx, const std::string& address) {
    zmq::socket_t s{ctx, zmq::socket_type::pub};
    s.set(zmq::sockopt::linger, 0);
    s.bind(address);
    return s;
  }
};

TEST(RobotLink, GarbageIsCountedAndAPeerOfAnotherVersionIsAnError) {
  RawRobotAndController link;
  zmq::socket_t& pub = link.pub;
  RemoteRobot& robot = link.robot;
  RobotMeasurement m = buffer();
  std::vector<std::uint8_t> b;
  encodeMeasurement(sample(), MeasurementHeader{}, b);
  b[70] ^= 0xFF;  // CRC no longer matches
  // PUB/SUB drops what precedes the subscription: resend until the robot counted one (no fixed sleep,
  // which a loaded machine outlasts). read() returns false on garbage each time, and never crashes.
  auto checksum_refusals = [&] { return robot.stats().refused[static_cast<std::size_t>(ProtocolError::Checksum)]; };
  for (int k = 0; k < 100 && checksum_refusals() == 0; ++k) {
    pub.send(zmq::const_buffer(b.data(), b.size()));
    EXPECT_FALSE(robot.read(m));  // garbage only: no measurement
  }
  EXPECT_GE(checksum_refusals(), 1);
  EXPECT_FALSE(robot.connected());

  encodeMeasurement(sample(), MeasurementHeader{}, b);
  b[4] = 9;  // protocol version 9
  rewriteCrc(b);
  pub.send(zmq::const_buffer(b.data(), b.size()));
  try {
    robot.read(m);
    FAIL() << "a robot of protocol version 9 was accepted";
  } catch (const ProtocolVersionError& e) {
    EXPECT_NE(std::string(e.what()).find("version 9"), std::string::npos) << e.what();
  }
}

// The controller's side of the sequence numbers (issue 29's mutation check: ignoring them failed no
// test): a measurement replayed or older than the last one read is refused and counted stale, and a
// gap in the sequence is counted as the robot's cycles this controller did not answer.
TEST(RobotLink, ControllerRefusesReplayedMeasurementsAndCountsGaps) {
  RawRobotAndController link(/*loss_timeout_s=*/0.2);
  zmq::socket_t& pub = link.pub;
  RemoteRobot& robot = link.robot;
  RobotMeasurement m = buffer();
  std::vector<std::uint8_t> b;
  auto send = [&](std::uint64_t sequence, double time_s) {
    RobotMeasurement s = sample();
    s.time_s = time_s;
    MeasurementHeader h;
    h.sequence = sequence;
    encodeMeasurement(s, h, b);
    pub.send(zmq::const_buffer(b.data(), b.size()));
  };
  // The first measurement, resent until the subscription is up (sequence 5 each time: the first one
  // read is taken, the repeats that follow are replays).
  bool up = false;
  for (int k = 0; k < 100 && !up; ++k) {
    send(5, 0.05);
    up = robot.read(m);
  }
  ASSERT_TRUE(up);
  EXPECT_EQ(robot.lastHeader().sequence, 5u);
  // The subscriber keeps only the newest message (conflate): one message per read() from here on.
  send(8, 0.08);  // newer; 6 and 7 never came
  ASSERT_TRUE(robot.read(m));
  EXPECT_EQ(robot.lastHeader().sequence, 8u);
  EXPECT_DOUBLE_EQ(m.time_s, 0.08);
  EXPECT_EQ(robot.missedCycles(), 2);
  auto stale = [&] { return robot.stats().refused[static_cast<std::size_t>(ProtocolError::Stale)]; };
  const long stale_before = stale();
  send(8, 0.08);  // a replay of the last one: refused, and nothing new within the loss timeout
  EXPECT_FALSE(robot.read(m));
  EXPECT_EQ(stale() - stale_before, 1);
  EXPECT_EQ(robot.lastHeader().sequence, 8u);
  EXPECT_TRUE(robot.lost());
}

TEST(RobotLink, RobotRefusesFutureStaleAndOutOfLimitReferencesAndCountsEveryDrop) {
  // Issue 23: a reference to a measurement not yet published was taken, and after it every genuine one
  // looked older and was dropped uncounted; 1e6 rad was taken as a reference.
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1, free now
  RobotServerLink server(address, kN);
  server.setJointLimits(Eigen::VectorXd::Constant(kN, -1.0), Eigen::VectorXd::Constant(kN, 1.0));
  zmq::context_t ctx{1};
  zmq::socket_t pub{ctx, zmq::socket_type::pub};
  pub.set(zmq::sockopt::linger, 0);
  pub.connect(referenceAddress(address));
  std::vector<std::uint8_t> b;
  auto send = [&](std::uint64_t sequence, double q) {
    ReferenceHeader h;
    h.measurement_sequence = sequence;
    encodeReferences(Eigen::VectorXd::Constant(kN, q), h, b);
    pub.send(zmq::const_buffer(b.data(), b.size()));
  };
  MeasurementHeader h;
  server.publish(sample(), h);
  bool up = false;  // the subscription takes a moment: resend until the first genuine reference is in
  for (int k = 0; k < 100 && !up; ++k) {
    send(h.sequence, 0.25);
    up = server.waitForReferences(h.sequence, 0.05);
  }
  ASSERT_TRUE(up);
  auto refused = [&](ProtocolError e) { return server.stats().refused[static_cast<std::size_t>(e)]; };

  send(h.sequence + 1000, 0.5);  // answers a measurement never published
  EXPECT_FALSE(server.waitForReferences(h.sequence, 0.2));
  EXPECT_EQ(refused(ProtocolError::Future), 1);
  EXPECT_TRUE(server.references().isApproxToConstant(0.25));
  server.publish(sample(), h);  // the genuine controller goes on, and is still heard
  send(h.sequence, 0.3);
  EXPECT_TRUE(server.waitForReferences(h.sequence, 1.0));
  EXPECT_TRUE(server.references().isApproxToConstant(0.3));

  send(h.sequence - 1, 0.4);  // older than the last taken
  EXPECT_FALSE(server.waitForReferences(h.sequence, 0.2));
  EXPECT_EQ(refused(ProtocolError::Stale), 1);

  server.publish(sample(), h);
  send(h.sequence, 1e6);  // finite, but no joint goes there: refused, the last references hold
  EXPECT_FALSE(server.waitForReferences(h.sequence, 0.2));
  EXPECT_EQ(refused(ProtocolError::JointLimits), 1);
  EXPECT_TRUE(server.references().isApproxToConstant(0.3));
  send(h.sequence, 1.0 + 0.5 * RobotServerLink::kReferenceLimitSlack_rad);  // rounding past a limit: clamped
  EXPECT_TRUE(server.waitForReferences(h.sequence, 1.0));
  EXPECT_EQ(server.stats().clamped, 1);
  EXPECT_TRUE(server.references().isApproxToConstant(1.0));

  const ProtocolStats& st = server.stats();
  EXPECT_EQ(st.received, st.accepted + st.refusedTotal()) << "a message counted nowhere";
  EXPECT_EQ(std::string(toString(ProtocolError::Future)), "future");
}

// The robot's side serving in a thread: a measurement every 10 ms, waiting for its references. Its
// statistics are read after stop() (they belong to the serving thread while it runs).
class ServingRobot {
 public:
  explicit ServingRobot(RobotServerLink& link) : link_(link) {}
  ~ServingRobot() { stop(); }
  void start() {
    stop_ = false;
    thread_ = std::thread([this] {
      RobotMeasurement s = sample();
      MeasurementHeader h;
      while (!stop_) {
        link_.publish(s, h);
        link_.waitForReferences(h.sequence, 0.01);
      }
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  RobotServerLink& link_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

AuthorizedKeys authorizing(const CurveKeys& client) {
  AuthorizedKeys a;
  a.keys.push_back(decodeCurvePublicKey(client.public_key));
  return a;
}

// Issue 23: the robot protocol was plain TCP without authentication: whoever reached the port
// commanded the robot. With the robot's key pair and authorized keys, a controller with another key
// gets neither measurements nor a hearing (its handshakes are counted), a listed one walks.
TEST(RobotLink, CurveWithAuthorizedKeysServesOnlyListedControllers) {
  const std::string address = testing::freeLoopbackAddress();
  const CurveKeys robot_keys = CurveKeys::generate(), controller = CurveKeys::generate(), intruder = CurveKeys::generate();
  RobotServerLink server(address, kN, RobotLinkSecurity{robot_keys, authorizing(controller)});
  ServingRobot serving(server);
  RemoteRobotOptions o;
  o.address = address;
  o.n_joints = kN;
  o.connect_timeout_s = 1.0;
  o.server_public_key = robot_keys.public_key;
  {
    o.client_keys = intruder;
    RemoteRobot robot(o);
    serving.start();
    RobotMeasurement m = buffer();
    EXPECT_FALSE(robot.read(m)) << "a controller with an unknown key heard the robot";
    EXPECT_FALSE(robot.writePositionReferences(Eigen::VectorXd::Constant(kN, 0.1)));
    // Its handshakes reach the robot's handler (a loaded machine may take a while).
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (server.refusedHandshakes() < 1 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    serving.stop();
  }
  EXPECT_EQ(server.stats().received, 0);
  EXPECT_GE(server.stats().refused_handshakes, 1);
  EXPECT_EQ(server.stats().refused_keys, 1);
  // Without any key (plain TCP) it is not heard either.
  {
    RemoteRobotOptions plain = o;
    plain.server_public_key.clear();
    plain.client_keys.reset();
    RemoteRobot robot(plain);
    serving.start();
    RobotMeasurement m = buffer();
    EXPECT_FALSE(robot.read(m));
    serving.stop();
  }
  EXPECT_EQ(server.stats().received, 0);
  // The listed controller.
  o.client_keys = controller;
  o.connect_timeout_s = 5.0;
  RemoteRobot robot(o);
  serving.start();
  RobotMeasurement m = buffer();
  ASSERT_TRUE(robot.read(m));
  EXPECT_TRUE(m.joint_positions.isApprox(sample().joint_positions));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int answered = 0; answered < 100 && std::chrono::steady_clock::now() < end;)
    if (robot.read(m) && robot.writePositionReferences(Eigen::VectorXd::Constant(kN, 0.1))) ++answered;
  serving.stop();
  EXPECT_GT(server.stats().accepted, 0);
  EXPECT_TRUE(server.references().isApproxToConstant(0.1));
  EXPECT_NE(robot.describe().find("CURVE"), std::string::npos);
}

// A captured controller session sent again byte for byte to the robot's reference port: over plain
// TCP the old references arrive (the robot's subscriber keeps only the newest, which the sequence
// check then judges); over CURVE nothing arrives at all.
TEST(RobotLink, AReplayedControllerSessionCommandsNothing) {
  auto replayed = [](const std::optional<CurveKeys>& robot_keys, const std::optional<CurveKeys>& controller) {
    const int port = testing::freeLoopbackPortPair();
    const std::string address = "tcp://127.0.0.1:" + std::to_string(port);
    RobotLinkSecurity security;
    security.keys = robot_keys;
    if (controller) security.authorized = authorizing(*controller);
    RobotServerLink server(address, kN, security);
    ServingRobot serving(server);
    std::vector<std::vector<std::uint8_t>> bytes;
    {
      const int relay_port = testing::freeLoopbackPortPair();
      testing::TcpCaptureRelay measurements(relay_port, port), references(relay_port + 1, port + 1);
      RemoteRobotOptions o;
      o.address = "tcp://127.0.0.1:" + std::to_string(relay_port);
      o.n_joints = kN;
      o.connect_timeout_s = 5.0;
      if (robot_keys) o.server_public_key = robot_keys->public_key;
      o.client_keys = controller;
      {
        RemoteRobot robot(o);
        serving.start();
        RobotMeasurement m = buffer();
        // Answer 100 measurements (a generous deadline: a loaded machine loses some to the loss timeout).
        const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        for (int answered = 0; answered < 100 && std::chrono::steady_clock::now() < end;)
          if (robot.read(m) && robot.writePositionReferences(Eigen::VectorXd::Constant(kN, 0.1 + 0.001 * answered)))
            ++answered;
        serving.stop();
      }
      EXPECT_GT(server.stats().accepted, 10);
      // The controller is gone; let the relay see its connection close.
      const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
      while (std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      bytes = references.captured();
    }
    EXPECT_GT(testing::capturedBytes(bytes), 10 * kReferenceSize(kN));
    const ProtocolStats before = server.stats();
    {
      testing::RawReplay replay(port + 1, bytes);
      serving.start();
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(1);
      while (std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      serving.stop();
    }
    const ProtocolStats& after = server.stats();
    EXPECT_EQ(after.received, after.accepted + after.refusedTotal());
    return std::pair<long, long>(after.received - before.received, after.accepted - before.accepted);
  };
  const auto plain = replayed(std::nullopt, std::nullopt);
  EXPECT_GT(plain.first, 0) << "the plain replay did not arrive: the capture is not a session";
  const CurveKeys robot_keys = CurveKeys::generate(), controller = CurveKeys::generate();
  const auto curve = replayed(robot_keys, controller);
  EXPECT_EQ(curve.first, 0) << "replayed CURVE bytes delivered a message";
  EXPECT_EQ(curve.second, 0) << "a replayed reference was taken";
}

}  // namespace
}  // namespace telewalk::io
