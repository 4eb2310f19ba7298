// The robot -> operator state message: layout, round trip, refusals; and the channel over loopback.
#include "io/robot_state_link.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "io/crc32.hpp"
#include "../support/free_port.hpp"

namespace telewalk::io {
namespace {

RobotState sample(int n) {
  RobotState s;
  s.safety = RobotSafety::LinkTimeout;
  s.contact[1] = false;
  s.session = 77;
  s.sequence = 12;
  s.command_timestamp_s = 1.7e9;
  s.timestamp_s = 1.7e9 + 0.01;
  s.robot_time_s = 3.5;
  s.X_WB.translation() << 1, 2, 0.6;
  s.received = 20;
  s.accepted = 18;
  s.dropped = 2;
  s.joint_positions = Eigen::VectorXd::LinSpaced(n, -1, 1);
  return s;
}

TEST(RobotStateLink, RoundTripAndLayout) {
  std::vector<std::uint8_t> b;
  encodeRobotState(sample(4), b);
  ASSERT_EQ(b.size(), kRobotStateSize(4));
  EXPECT_EQ(std::memcmp(b.data(), "TWRS", 4), 0);
  EXPECT_EQ(b[6], 1);  // safety: link timeout
  EXPECT_EQ(b[7], 1);  // contacts: left only
  RobotState out;
  ASSERT_TRUE(decodeRobotState(b.data(), b.size(), out));
  EXPECT_EQ(out.safety, RobotSafety::LinkTimeout);
  EXPECT_TRUE(out.contact[0]);
  EXPECT_FALSE(out.contact[1]);
  EXPECT_EQ(out.sequence, 12u);
  EXPECT_EQ(out.accepted, 18u);
  EXPECT_EQ(out.dropped, 2u);
  EXPECT_DOUBLE_EQ(out.command_timestamp_s, 1.7e9);
  EXPECT_TRUE(out.joint_positions.isApprox(sample(4).joint_positions));
  EXPECT_TRUE(out.X_WB.isApprox(sample(4).X_WB));
}

TEST(RobotStateLink, CorruptMessagesAreRefused) {
  std::vector<std::uint8_t> good;
  encodeRobotState(sample(3), good);
  auto refused = [](std::vector<std::uint8_t> b, bool fix_crc) {
    if (fix_crc) {
      const std::uint32_t c = crc32(b.data(), b.size() - 4);
      std::memcpy(b.data() + b.size() - 4, &c, 4);
    }
    RobotState out;
    out.sequence = 999;
    const bool ok = decodeRobotState(b.data(), b.size(), out);
    return !ok && out.sequence == 999;
  };
  auto b = good;
  b[20] ^= 1;
  EXPECT_TRUE(refused(b, false));  // CRC
  b = good;
  b[6] = 9;
  EXPECT_TRUE(refused(b, true));  // safety value
  b = good;
  const double nan = std::nan("");
  std::memcpy(b.data() + 148, &nan, 8);
  EXPECT_TRUE(refused(b, true));  // a NaN joint
  b = good;
  b.pop_back();
  EXPECT_TRUE(refused(b, false));  // size
}

TEST(RobotStateLink, TheOperatorHearsTheRobotAndMeasuresTheRoundTrip) {
  const std::string address = testing::freeLoopbackAddress();  // P and P + 1, free now
  RobotStatePublisher pub(address, 3);
  RobotStateReceiver rx(address);
  RobotState s = sample(3);
  for (int k = 0; k < 2000 && rx.received() == 0; ++k) {  // up to 10 s: a deadline, not a window
    s.command_timestamp_s = systemClockSeconds();
    ++s.sequence;
    pub.publish(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    rx.poll(systemClockSeconds());
  }
  ASSERT_GT(rx.received(), 0);
  ASSERT_TRUE(rx.latest());
  EXPECT_EQ(rx.latest()->accepted, 18u);
  ASSERT_FALSE(rx.roundTripsMs().empty());
  EXPECT_GE(rx.roundTripsMs().back(), 0);
  EXPECT_LT(rx.roundTripsMs().back(), 1000);
}

}  // namespace
}  // namespace telewalk::io
