// Issue 13 for src/io: TOML files are read only when they are regular files of bounded size, a path key
// that names no file fails at its key; the link's replay protection survives session switches.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "io/config.hpp"
#include "io/operator_link.hpp"

namespace telewalk::io {
namespace {

namespace fs = std::filesystem;

class ConfigFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("telewalk_input_limits_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string loadError(const fs::path& p) {
    try {
      ConfigFile::load(p);
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), p.string());
      return e.what();
    }
    ADD_FAILURE() << "no error for " << p;
    return {};
  }
  fs::path dir_;
};

TEST_F(ConfigFileTest, OnlyRegularFilesOfBoundedSize) {
  EXPECT_NE(loadError(dir_).find("is a folder"), std::string::npos);
  EXPECT_NE(loadError("/dev/zero").find("not a regular file"), std::string::npos);
  EXPECT_NE(loadError(dir_ / "absent.toml").find("no such file"), std::string::npos);
  const fs::path big = dir_ / "big.toml";
  std::ofstream(big) << "a = 1\n";
  fs::resize_file(big, ConfigFile::kMaxFileBytes + 1);
  EXPECT_NE(loadError(big).find("larger than the 16 MiB"), std::string::npos);
}

TEST_F(ConfigFileTest, FilePathKeysMustNameAFile) {
  std::ofstream(dir_ / "robot.toml") << "name = \"x\"\n";
  const fs::path cfg = dir_ / "walk.toml";
  std::ofstream(cfg) << "folder = \".\"\nmissing = \"nope.toml\"\ngood = \"robot.toml\"\n";
  const ConfigFile f = ConfigFile::load(cfg);
  EXPECT_EQ(f.root().getFilePath("good"), dir_ / "robot.toml");
  for (const char* key : {"folder", "missing"}) {
    try {
      f.root().getFilePath(key);
      ADD_FAILURE() << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), key);
      EXPECT_EQ(e.line(), std::string(key) == "folder" ? 1 : 2) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::string(key) == "folder" ? "is a folder" : "no such file"),
                std::string::npos)
          << e.what();
    }
  }
}

OperatorCommand command(std::uint64_t session, std::uint64_t seq) {
  OperatorCommand c;
  c.session = session;
  c.sequence = seq;
  c.timestamp_s = systemClockSeconds();
  c.user_speed_mps = 0.3;
  return c;
}

TEST(SessionIds, AreOrderedByStartTimeAndCarryIt) {
  const std::uint64_t a = makeSessionId(1.7e9, 1023), b = makeSessionId(1.7e9 + 1e-3, 0);
  EXPECT_LT(a, b);
  EXPECT_NEAR(sessionStartSeconds(b), 1.7e9 + 1e-3, 1e-5);
  // A session that claims to start in the future is out of range.
  MessageBuffer buf;
  OperatorCommand c = command(makeSessionId(systemClockSeconds() + 3600, 0), 1);
  encode(c, buf);
  OperatorCommand out;
  EXPECT_EQ(decode(buf.data(), buf.size(), LinkLimits{}, systemClockSeconds(), out), DropReason::OutOfRange);
  c.session = makeSessionId(systemClockSeconds() - 1, 0);
  encode(c, buf);
  EXPECT_FALSE(decode(buf.data(), buf.size(), LinkLimits{}, systemClockSeconds(), out));
}

TEST(LinkReplay, OldSessionsAreRejectedAfterASwitchAndSessionsAreCounted) {
  RobotCommandReceiver robot("tcp://127.0.0.1:*", LinkLimits{});
  OperatorPublisher wire(robot.endpoint());
  const double now = systemClockSeconds();
  const std::uint64_t old_session = makeSessionId(now - 60, 7), new_session = makeSessionId(now - 1, 9);
  auto send = [&](std::uint64_t session, std::uint64_t seq) {
    MessageBuffer buf;
    encode(command(session, seq), buf);  // fresh timestamp: only the session can tell a replay
    wire.publishRaw(buf.data(), buf.size());
  };
  auto drain = [&](long received) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (robot.stats().received < received && std::chrono::steady_clock::now() < end) {
      robot.poll(systemClockSeconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  };
  // PUB/SUB drops what is sent before the connection is up: repeat the first message until it lands.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  std::uint64_t seq = 0;
  while (!robot.latest() && std::chrono::steady_clock::now() < end) {
    send(old_session, ++seq);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    robot.poll(systemClockSeconds());
  }
  ASSERT_TRUE(robot.latest());
  send(new_session, 1);
  const auto end2 = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (robot.latest()->session != new_session && std::chrono::steady_clock::now() < end2) {
    robot.poll(systemClockSeconds());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(robot.latest()->session, new_session);
  // The attack of the issue: the old session's messages 1..20 again, with fresh timestamps,
  // interleaved with the live operator.
  const long received = robot.stats().received;
  for (std::uint64_t s = 1; s <= 20; ++s) {
    send(old_session, s);
    send(old_session, seq + s);  // also "newer" sequence numbers of the old session
    send(new_session, s + 1);
  }
  drain(received + 60);
  const LinkStats& st = robot.stats();
  ASSERT_EQ(st.received, received + 60);
  EXPECT_EQ(st.dropped[static_cast<int>(DropReason::OldSession)], 40);
  EXPECT_EQ(robot.latest()->session, new_session);
  EXPECT_EQ(robot.latest()->sequence, 21u);
  EXPECT_EQ(st.sessions, 2);  // two sessions, however often they interleave
}

}  // namespace
}  // namespace telewalk::io
