// The operator link: every kind of bad message is dropped and counted by reason, never acted on; the
// latest valid command is kept; a restarted operator is accepted; an emergency stop latches; with CURVE
// keys a publisher without the robot's public key is not heard. Loopback only, bounded in time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <random>
#include <filesystem>
#include <fstream>
#include <thread>

#include "io/config.hpp"
#include "io/operator_link.hpp"
#include "../support/tcp_capture.hpp"

namespace telewalk::io {
namespace {

OperatorCommand validCommand(std::uint64_t session, std::uint64_t seq) {
  OperatorCommand c;
  c.session = session;
  c.sequence = seq;
  c.timestamp_s = systemClockSeconds();
  c.user_speed_mps = 0.1;
  c.user_yaw_rad = 0.2;
  c.H_T_left_hand.translation() << 0.1, 0.2, -0.3;
  c.H_T_right_hand.translation() << 0.1, -0.2, -0.3;
  c.head = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  return c;
}

// Rewrites the CRC after a deliberate change, so that the change itself is what gets tested.
void fixCrc(MessageBuffer& b) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < kMessageSize - 4; ++i) {
    c ^= b[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  c = ~c;
  std::memcpy(b.data() + kMessageSize - 4, &c, 4);
}

std::optional<DropReason> check(const MessageBuffer& b, double now = systemClockSeconds()) {
  OperatorCommand out;
  return decode(b.data(), b.size(), LinkLimits{}, now, out);
}

TEST(OperatorLink, RoundTrip) {
  const OperatorCommand c = validCommand(7, 3);
  MessageBuffer b;
  encode(c, b);
  OperatorCommand d;
  ASSERT_FALSE(decode(b.data(), b.size(), LinkLimits{}, c.timestamp_s, d));
  EXPECT_EQ(d.session, 7u);
  EXPECT_EQ(d.sequence, 3u);
  EXPECT_DOUBLE_EQ(d.timestamp_s, c.timestamp_s);
  EXPECT_DOUBLE_EQ(d.user_speed_mps, 0.1);
  EXPECT_LT((d.H_T_left_hand.matrix() - c.H_T_left_hand.matrix()).norm(), 1e-12);
  EXPECT_LT(d.head.angularDistance(c.head), 1e-12);
}

TEST(OperatorLink, EachBadMessageHasItsReason) {
  MessageBuffer good;
  encode(validCommand(1, 1), good);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    OperatorCommand out;
    EXPECT_EQ(decode(good.data(), good.size() - 1, LinkLimits{}, systemClockSeconds(), out), DropReason::Size);
  }
  MessageBuffer b = good;
  b[0] = 'X';
  EXPECT_EQ(check(b), DropReason::Magic);
  b = good;
  b[4] = 9;  // version 9
  fixCrc(b);
  EXPECT_EQ(check(b), DropReason::Version);
  b = good;
  b[100] ^= 0x40;  // a flipped bit in a hand target
  EXPECT_EQ(check(b), DropReason::Checksum);
  b = good;
  b[6] = 7;  // type 7
  fixCrc(b);
  EXPECT_EQ(check(b), DropReason::Type);
  auto with = [&](auto edit) {
    OperatorCommand c = validCommand(1, 1);
    edit(c);
    MessageBuffer m;
    encode(c, m);
    return check(m);
  };
  EXPECT_EQ(with([&](OperatorCommand& c) { c.user_speed_mps = nan; }), DropReason::NonFinite);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.H_T_left_hand.translation().x() = std::numeric_limits<double>::infinity(); }),
            DropReason::NonFinite);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.timestamp_s = nan; }), DropReason::NonFinite);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.user_speed_mps = 12.0; }), DropReason::OutOfRange);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.user_speed_mps = -0.5; }), DropReason::OutOfRange);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.H_T_right_hand.translation() << 3, 0, 0; }), DropReason::OutOfRange);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.timestamp_s -= 1.0; }), DropReason::Stale);
  EXPECT_EQ(with([&](OperatorCommand& c) { c.timestamp_s += 5.0; }), DropReason::OutOfRange);
  // A quaternion that is not a rotation.
  b = good;
  const double two = 2.0;
  std::memcpy(b.data() + 160, &two, 8);
  fixCrc(b);
  EXPECT_EQ(check(b), DropReason::OutOfRange);
}

struct Loopback {
  RobotCommandReceiver robot;
  std::string address;
  explicit Loopback(const std::optional<CurveKeys>& keys = std::nullopt)
      : robot("tcp://127.0.0.1:*", LinkLimits{}, keys), address(robot.endpoint()) {}
  // Publishes `send` repeatedly (PUB/SUB drops messages sent before the connection is up) until the
  // robot has received something or the time runs out; returns whether anything arrived.
  template <typename F>
  bool until(F&& send, double seconds = 2.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      send();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (robot.poll(systemClockSeconds()) || robot.stats().received > 0) return true;
    }
    return false;
  }
};

TEST(OperatorLinkLoopback, GarbageAndNanFloodsChangeNothing) {
  Loopback lb;
  OperatorPublisher op(lb.address);
  std::uint64_t seq = 0;
  ASSERT_TRUE(lb.until([&] { op.publish(validCommand(op.session(), ++seq)); }));
  ASSERT_TRUE(lb.robot.latest());
  const OperatorCommand before = *lb.robot.latest();
  const long accepted_before = lb.robot.stats().accepted;
  const long received_before = lb.robot.stats().received;
  const long dropped_before = lb.robot.stats().dropped_total();
  std::mt19937 rng(5);
  long sent = 0;
  for (int i = 0; i < 500; ++i) {
    std::vector<std::uint8_t> junk(1 + rng() % 400);
    for (auto& x : junk) x = static_cast<std::uint8_t>(rng());
    op.publishRaw(junk.data(), junk.size());
    OperatorCommand bad = validCommand(op.session(), ++seq);
    bad.H_T_left_hand.translation().y() = std::numeric_limits<double>::quiet_NaN();
    op.publish(bad);
    sent += 2;
    // In batches of 40 messages, the robot taking each batch before the next (polled, 1 s at most), so
    // that the publisher's high-water mark (100) is never reached. Paced by a 2 ms sleep instead, a
    // loaded machine lost up to a fifth of the flood and the bounds had been lowered to 400 / 800.
    if (i % 20 == 19) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(1);
      while (lb.robot.stats().received < received_before + sent && std::chrono::steady_clock::now() < end) {
        lb.robot.poll(systemClockSeconds());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
  }
  const LinkStats& st = lb.robot.stats();
  EXPECT_EQ(st.accepted, accepted_before);
  EXPECT_EQ(st.received, st.accepted + st.dropped_total());
  // Whatever arrived was dropped. Not all of it arrives: even in these batches libzmq's PUB over TCP
  // lost 0-21 of the 1000 (measured 2026-12-21 in 30 runs, idle and beside two CPU hogs, with and
  // without the junk; the cause inside libzmq was not found). Bounds: 5 % lost at most.
  EXPECT_GE(st.received - received_before, 950);
  EXPECT_GE(st.dropped_total() - dropped_before, 950);
  EXPECT_GE(st.dropped[static_cast<int>(DropReason::NonFinite)], 450);
  EXPECT_EQ(lb.robot.latest()->sequence, before.sequence);
  EXPECT_FALSE(lb.robot.emergencyStop());
}

TEST(OperatorLinkLoopback, OutOfOrderRestartAndEmergencyStop) {
  Loopback lb;
  {
    OperatorPublisher op(lb.address);
    ASSERT_TRUE(lb.until([&] { op.publish(validCommand(op.session(), 100)); }));
    const long out_of_order = lb.robot.stats().dropped[static_cast<int>(DropReason::OutOfOrder)];
    op.publish(validCommand(op.session(), 50));  // older sequence: dropped
    op.publish(validCommand(op.session(), 101));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (lb.robot.latest()->sequence != 101 && std::chrono::steady_clock::now() < end) {
      lb.robot.poll(systemClockSeconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_EQ(lb.robot.latest()->sequence, 101u);
    EXPECT_GT(lb.robot.stats().dropped[static_cast<int>(DropReason::OutOfOrder)], out_of_order);
  }
  // A restarted operator has a new session and starts its sequence again: accepted.
  OperatorPublisher again(lb.address);
  const auto first_session = lb.robot.latest()->session;
  ASSERT_NE(again.session(), first_session);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (lb.robot.latest()->session == first_session && std::chrono::steady_clock::now() < end) {
    again.publish(validCommand(again.session(), 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    lb.robot.poll(systemClockSeconds());
  }
  EXPECT_EQ(lb.robot.latest()->session, again.session());
  EXPECT_EQ(lb.robot.stats().sessions, 2);
  OperatorCommand stop = validCommand(again.session(), 2);
  stop.type = OperatorMessageType::EmergencyStop;
  const auto end2 = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!lb.robot.emergencyStop() && std::chrono::steady_clock::now() < end2) {
    again.publish(stop);
    stop.sequence++;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    lb.robot.poll(systemClockSeconds());
  }
  EXPECT_TRUE(lb.robot.emergencyStop());
  // The stop latches: later ordinary commands do not clear it.
  again.publish(validCommand(again.session(), 1000));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  lb.robot.poll(systemClockSeconds());
  EXPECT_TRUE(lb.robot.emergencyStop());
}

TEST(OperatorLinkLoopback, CurveKeysKeepOutAPublisherWithoutTheServerKey) {
  const CurveKeys server = CurveKeys::generate();
  Loopback lb(server);
  // Wrong server key: the handshake fails, nothing is delivered.
  const CurveKeys other = CurveKeys::generate();
  {
    OperatorPublisher intruder(lb.address, other.public_key);
    std::uint64_t seq = 0;
    EXPECT_FALSE(lb.until([&] { intruder.publish(validCommand(intruder.session(), ++seq)); }, 1.0));
  }
  // No encryption at all: not heard either.
  {
    OperatorPublisher plain(lb.address);
    std::uint64_t seq = 0;
    EXPECT_FALSE(lb.until([&] { plain.publish(validCommand(plain.session(), ++seq)); }, 1.0));
  }
  EXPECT_EQ(lb.robot.stats().received, 0);
  // The right key gets through.
  OperatorPublisher op(lb.address, server.public_key);
  std::uint64_t seq = 0;
  EXPECT_TRUE(lb.until([&] { op.publish(validCommand(op.session(), ++seq)); }, 3.0));
  EXPECT_GE(lb.robot.stats().accepted, 1);
}

// Issue 30: messages handed over in process (an operator on simulated time) get the socket path's
// checks, on the clock the caller gives: a session that starts at simulated time 0 is accepted at 5 s,
// a repeated sequence is out of order, a truncated message has the wrong size, a stale one is stale.
TEST(OperatorLink, InProcessMessagesGetTheSameChecksOnTheCallersClock) {
  RobotCommandReceiver robot("tcp://127.0.0.1:*", LinkLimits{});
  OperatorCommand c = validCommand(makeSessionId(0.0, 1), 1);
  c.timestamp_s = 4.99;
  MessageBuffer b;
  encode(c, b);
  EXPECT_TRUE(robot.accept(b.data(), b.size(), 5.0));
  EXPECT_DOUBLE_EQ(robot.latestArrival(), 5.0);
  EXPECT_FALSE(robot.accept(b.data(), b.size(), 5.01));
  EXPECT_FALSE(robot.accept(b.data(), b.size() - 1, 5.01));
  c.sequence = 2;
  c.timestamp_s = 1.0;  // 4 s old at 5 s
  encode(c, b);
  EXPECT_FALSE(robot.accept(b.data(), b.size(), 5.0));
  const LinkStats& s = robot.stats();
  EXPECT_EQ(s.received, 4);
  EXPECT_EQ(s.accepted, 1);
  EXPECT_EQ(s.dropped[static_cast<std::size_t>(DropReason::OutOfOrder)], 1);
  EXPECT_EQ(s.dropped[static_cast<std::size_t>(DropReason::Size)], 1);
  EXPECT_EQ(s.dropped[static_cast<std::size_t>(DropReason::Stale)], 1);
  EXPECT_EQ(robot.latest()->sequence, 1u);
}

// Polls the robot until `done()` or the deadline (generous: this is not a timing test).
template <typename F>
bool pollUntil(RobotCommandReceiver& robot, F&& done, double seconds = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    robot.poll(systemClockSeconds());
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

AuthorizedKeys authorizing(const std::vector<CurveKeys>& clients) {
  AuthorizedKeys a;
  a.source = "test";
  for (const CurveKeys& k : clients) a.keys.push_back(decodeCurvePublicKey(k.public_key));
  return a;
}

int portOf(const std::string& endpoint) { return std::stoi(endpoint.substr(endpoint.rfind(':') + 1)); }

// Issue 23: CURVE without a ZAP handler let in anyone holding the robot's public key (public by
// design). With authorized keys, an operator whose own key is not listed gets no connection: none of
// its messages is received, and its handshakes are counted.
TEST(OperatorLinkLoopback, AuthorizedKeysLetInOnlyListedOperatorsAndCountTheOthers) {
  const CurveKeys server = CurveKeys::generate(), friendly = CurveKeys::generate(), intruder = CurveKeys::generate();
  RobotCommandReceiver robot("tcp://127.0.0.1:*", LinkLimits{}, server, authorizing({friendly}));
  const std::string address = robot.endpoint();
  EXPECT_TRUE(robot.stats().clients_authenticated);
  {
    OperatorPublisher op(address, server.public_key, intruder);  // knows the robot's key, is not listed
    std::uint64_t seq = 0;
    EXPECT_TRUE(pollUntil(robot, [&] {
      op.publish(validCommand(op.session(), ++seq));
      return robot.stats().refused_handshakes >= 1;
    }));
    EXPECT_EQ(robot.stats().received, 0);
    EXPECT_EQ(robot.stats().refused_keys, 1);
  }
  OperatorPublisher op(address, server.public_key, friendly);
  std::uint64_t seq = 0;
  EXPECT_TRUE(pollUntil(robot, [&] {
    op.publish(validCommand(op.session(), ++seq));
    return robot.stats().accepted >= 3;
  }));
  EXPECT_EQ(robot.stats().refused_keys, 1);
}

// A session captured on the wire and sent again byte for byte: over plain TCP the robot receives the
// old messages again (its sequence and age checks drop them); over CURVE it receives nothing, because
// the captured handshake answers a cookie of the old connection.
TEST(OperatorLinkLoopback, AReplayedCurveSessionDeliversNothing) {
  auto capture = [](const std::optional<CurveKeys>& server, const std::optional<CurveKeys>& client,
                    std::optional<AuthorizedKeys> authorized) {
    RobotCommandReceiver robot("tcp://127.0.0.1:*", LinkLimits{}, server, authorized);
    const int port = portOf(robot.endpoint());
    std::vector<std::vector<std::uint8_t>> bytes;
    {
      testing::TcpCaptureRelay relay(0, port);
      {
        OperatorPublisher op("tcp://127.0.0.1:" + std::to_string(relay.port()), server ? server->public_key : "", client);
        std::uint64_t seq = 0;
        EXPECT_TRUE(pollUntil(robot, [&] {
          op.publish(validCommand(op.session(), ++seq));
          return robot.stats().accepted >= 5;
        }));
      }
      // The operator is gone; its connection closes (the relay stops recording then).
      pollUntil(robot, [&] { return false; }, 0.2);
      bytes = relay.captured();
    }
    EXPECT_GT(testing::capturedBytes(bytes), 5 * kMessageSize);
    const long received = robot.stats().received, accepted = robot.stats().accepted;
    {
      testing::RawReplay replay(port, bytes);
      pollUntil(robot, [&] { return robot.stats().received > received; }, 2.0);
    }
    robot.poll(systemClockSeconds());
    EXPECT_EQ(robot.stats().accepted, accepted) << "a replayed message was accepted";
    return robot.stats().received - received;
  };
  // Plain TCP: the replay arrives (and is refused only by the link's own checks).
  EXPECT_GT(capture(std::nullopt, std::nullopt, std::nullopt), 0);
  // CURVE with authorized keys: nothing of the replay reaches the robot.
  const CurveKeys server = CurveKeys::generate(), friendly = CurveKeys::generate();
  EXPECT_EQ(capture(server, friendly, authorizing({friendly})), 0);
}

TEST(AuthorizedKeys, FileFormatAndEachMistakeAtItsLine) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_authkeys_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const CurveKeys a = CurveKeys::generate(), b = CurveKeys::generate();
  const auto file = (dir / "keys").string();
  std::ofstream(file) << "# operators\n\n  " << a.public_key << "  # the lab's headset\n" << b.public_key << "\r\n";
  const AuthorizedKeys k = AuthorizedKeys::load(file);
  ASSERT_EQ(k.keys.size(), 2u);
  EXPECT_TRUE(k.contains(decodeCurvePublicKey(b.public_key)));
  EXPECT_FALSE(k.contains(decodeCurvePublicKey(CurveKeys::generate().public_key)));
  auto error = [&](const std::string& text) {
    std::ofstream(file) << text;
    try {
      AuthorizedKeys::load(file);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("# one\n" + a.public_key + "\nnot-a-key\n").find(file + ":3:1"), std::string::npos);
  EXPECT_NE(error(a.public_key + "\n" + a.public_key + "\n").find(":2:1: this key is listed twice"), std::string::npos);
  EXPECT_NE(error(a.secret_key.substr(0, 39) + "\n").find("40 Z85 characters"), std::string::npos);
  EXPECT_NE(error("# nobody\n").find("no key"), std::string::npos);
  EXPECT_THROW(AuthorizedKeys::load(dir.string()), ConfigError);
  EXPECT_THROW(AuthorizedKeys::load((dir / "missing").string()), ConfigError);
  std::filesystem::remove_all(dir);
}

TEST(LoopbackEndpoint, OnlyThisHostsAddressesAreLoopback) {
  for (const char* e : {"tcp://127.0.0.1:6000", "tcp://127.3.2.1:1", "tcp://localhost:6000", "tcp://[::1]:6000",
                        "ipc:///tmp/x", "inproc://x"})
    EXPECT_TRUE(isLoopbackEndpoint(e)) << e;
  for (const char* e : {"tcp://*:6000", "tcp://0.0.0.0:6000", "tcp://192.168.1.2:6000", "tcp://eth0:6000",
                        "tcp://127.0.0.1.evil.org:6000", "tcp://[::]:6000", "udp://127.0.0.1:6000"})
    EXPECT_FALSE(isLoopbackEndpoint(e)) << e;
}

TEST(CurveKeys, SaveAndLoad) {
  const CurveKeys k = CurveKeys::generate();
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_curve_test_" + std::to_string(::getpid()) + ".key");
  k.save(path.string());
  const CurveKeys r = CurveKeys::load(path.string());
  EXPECT_EQ(r.public_key, k.public_key);
  EXPECT_EQ(r.secret_key, k.secret_key);
  std::ofstream(path) << "short\n";
  EXPECT_THROW(CurveKeys::load(path.string()), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace telewalk::io
