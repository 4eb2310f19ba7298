#pragma once
// The robot -> operator half of the operator link: what the robot accepted and how it stands, at
// 30-60 Hz, so that the operator knows whether the robot hears them (a wrong CURVE key, a dead robot)
// and how long a command takes to come back confirmed. The robot binds a PUB socket on the command
// port + 1 (CURVE server with the same key pair as the command socket); the operator subscribes.
//
// Wire format "TWRS", version 1, little-endian, kRobotStateSize(n) = 152 + 8 n bytes:
//   offset size  field
//   0      4     magic "TWRS"
//   4      2     version (1)
//   6      1     safety state: 0 ok, 1 stopped for a link timeout, 2 emergency stop, 3 fallen
//   7      1     contacts: bit 0 left foot, bit 1 right foot (measured)
//   8      4     message size in bytes, CRC included
//   12     4     joint count n
//   16     8     operator session of the last accepted command (0: none yet)
//   24     8     sequence of the last accepted command
//   32     8     that command's operator timestamp [s] (echoed: the operator measures the round trip)
//   40     8     robot timestamp [s], system clock, at sending
//   48     8     robot time [s] (its control clock)
//   56     56    base pose: position [m] x y z, orientation quaternion w x y z (the robot's estimate or
//                ground truth when it has it)
//   112    24    link counters: received, accepted, dropped (unsigned 64-bit)
//   136    12    reserved, 0
//   148    8 n   joint positions [rad]
//   148+8n 4     CRC-32 (IEEE 802.3) of every byte before it
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/operator_link.hpp"

namespace telewalk::io {

inline constexpr std::uint16_t kRobotStateVersion = 1;
constexpr std::size_t kRobotStateSize(int n) { return 152 + 8 * static_cast<std::size_t>(n); }

enum class RobotSafety : std::uint8_t { Ok = 0, LinkTimeout = 1, EmergencyStop = 2, Fallen = 3 };
const char* toString(RobotSafety s);

struct RobotState {
  RobotSafety safety = RobotSafety::Ok;
  bool contact[2] = {true, true};
  std::uint64_t session = 0, sequence = 0;
  double command_timestamp_s = 0;  ///< echo of the last accepted command's operator timestamp
  double timestamp_s = 0;          ///< robot's system clock at sending
  double robot_time_s = 0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::uint64_t received = 0, accepted = 0, dropped = 0;
  Eigen::VectorXd joint_positions;
};

void encodeRobotState(const RobotState& s, std::vector<std::uint8_t>& out);
/// Checks size, magic, version, safety value, CRC and finiteness; returns false (and leaves `out`
/// unchanged) when any fails. `out.joint_positions` is resized to the message's n.
bool decodeRobotState(const std::uint8_t* data, std::size_t size, RobotState& out);

/// tcp://host:P -> tcp://host:(P+1), the state socket of a robot whose commands arrive on P.
std::string robotStateAddress(const std::string& command_address);

/// Robot side: binds; publish() never blocks and allocates nothing once the buffer has its size.
class RobotStatePublisher {
 public:
  /// @param authorized with server_keys: only subscribers whose key is listed hear the robot
  RobotStatePublisher(const std::string& command_address, int n_joints,
                      const std::optional<CurveKeys>& server_keys = std::nullopt,
                      const std::optional<AuthorizedKeys>& authorized = std::nullopt);
  ~RobotStatePublisher();
  void publish(const RobotState& s);
  long published() const { return published_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::uint8_t> buf_;
  long published_ = 0;
};

/// Operator side: connects (CURVE client when the robot's public key is given) and keeps the newest state.
class RobotStateReceiver {
 public:
  /// @param client_keys the operator's key pair (a robot with authorized keys knows its public key);
  ///        none: a fresh pair (heard only by a robot without authorized keys)
  RobotStateReceiver(const std::string& command_address, const std::string& server_public_key = "",
                     const std::optional<CurveKeys>& client_keys = std::nullopt);
  ~RobotStateReceiver();
  /// Drains what arrived (non-blocking); `now_s` on the system clock. Each newly confirmed command
  /// sequence adds one round-trip sample (now - its echoed timestamp).
  void poll(double now_s);
  const std::optional<RobotState>& latest() const { return latest_; }
  long received() const { return received_; }
  long refused() const { return refused_; }
  const std::vector<double>& roundTripsMs() const { return rtt_ms_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::optional<RobotState> latest_;
  long received_ = 0, refused_ = 0;
  std::vector<double> rtt_ms_;
};

}  // namespace telewalk::io
