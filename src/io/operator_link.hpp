#pragma once
// The operator -> robot link: a versioned binary message over ZeroMQ PUB/SUB (no broker, unicast TCP).
//
// Wire format, version 1, little-endian, kMessageSize = 196 bytes:
//   offset size  field
//   0      4     magic "TWOP"
//   4      2     version (1)
//   6      2     type: 1 command, 2 emergency stop
//   8      8     session id, ordered by start: (microseconds since the epoch at the operator's start) << 10
//                | 10 random bits; a larger id is a restarted operator, a smaller one an old session
//   16     8     sequence number (strictly increasing within a session)
//   24     8     operator timestamp [s], system clock, at the capture of the sample
//   32     16    treadmill readout: user speed [m/s] (>= 0), user yaw [rad] in the treadmill frame
//   48     56    left hand target in the robot head frame H: position [m] (3 doubles), quaternion (w, x, y, z)
//   104    56    right hand target, same layout
//   160    32    head (neck) orientation relative to the home head, quaternion (w, x, y, z)
//   192    4     CRC-32 (IEEE 802.3) of bytes [0, 192)
// The robot keeps the latest valid command and never blocks its control loop on the network.
// Replay protection per link: the robot accepts a message only from the current session with a
// sequence number above the last accepted one, or from a newer session (which then becomes the
// current one); messages of older sessions are dropped ("old-session"), whatever their timestamp.
// A session id whose start time lies in the future (beyond max_future_s) is out of range.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "io/curve_auth.hpp"

namespace telewalk::io {

inline constexpr std::uint16_t kLinkVersion = 1;

enum class OperatorMessageType : std::uint16_t { Command = 1, EmergencyStop = 2 };

struct OperatorCommand {
  OperatorMessageType type = OperatorMessageType::Command;
  std::uint64_t session = 0;
  std::uint64_t sequence = 0;
  double timestamp_s = 0;                              ///< operator's system clock at capture
  double user_speed_mps = 0;  ///< treadmill: the operator's walking speed
  double user_yaw_rad = 0;    ///< treadmill: the operator's heading (the robot side applies eq. 1 with its own yaw)
  Eigen::Isometry3d H_T_left_hand = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d H_T_right_hand = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond head = Eigen::Quaterniond::Identity();  ///< neck command, relative to home
};

inline constexpr std::size_t kMessageSize = 4 + 2 + 2 + 8 + 8 + 8 + 16 + 56 + 56 + 32 + 4;  // 196
using MessageBuffer = std::array<std::uint8_t, kMessageSize>;

/// Why a message was dropped.
enum class DropReason { Size, Magic, Version, Checksum, Type, NonFinite, OutOfRange, Stale, OutOfOrder, OldSession, Count };

/// Bits of a session id below its start time (see the wire format).
inline constexpr int kSessionRandomBits = 10;
/// A session id that starts at `start_s` (system clock) with `random` in its low bits.
std::uint64_t makeSessionId(double start_s, std::uint64_t random);
/// The start time [s] a session id carries.
double sessionStartSeconds(std::uint64_t session);
const char* toString(DropReason r);

/// Limits of what a command may hold (robot side, TOML table [link]).
struct LinkLimits {
  double max_user_speed_mps = 3.0;   ///< treadmill speeds above this (or negative) are out of range
  double max_hand_distance_m = 1.0;  ///< hand target farther than this from the head is out of range
  double max_age_s = 0.25;           ///< older than this on arrival: stale
  double max_future_s = 0.05;        ///< timestamps this far in the future are out of range (clock skew)
};

void encode(const OperatorCommand& c, MessageBuffer& out);
/// Decodes and checks everything that can be checked without history (size, magic, version, CRC,
/// type, finite values, ranges, age against `now_s`). Returns the reason on failure.
std::optional<DropReason> decode(const std::uint8_t* data, std::size_t size, const LinkLimits& limits, double now_s,
                                 OperatorCommand& out);

/// Seconds on the system clock (what message timestamps use).
double systemClockSeconds();

/// Operator side: a PUB socket that connects to the robot.
class OperatorPublisher {
 public:
  /// @param server_public_key when non-empty, CURVE is used (the robot is the CURVE server).
  OperatorPublisher(const std::string& address, const std::string& server_public_key = "",
                    const std::optional<CurveKeys>& client_keys = std::nullopt);
  ~OperatorPublisher();
  void publish(const OperatorCommand& c);
  void publishRaw(const void* data, std::size_t size);  ///< for tests: garbage on the wire
  std::uint64_t session() const { return session_; }
  std::uint64_t nextSequence() { return ++sequence_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t session_ = 0, sequence_ = 0;
};

/// Link statistics, robot side.
struct LinkStats {
  long received = 0, accepted = 0;
  std::array<long, static_cast<std::size_t>(DropReason::Count)> dropped{};
  long sessions = 0;  ///< distinct operator sessions accepted (each newer than the one before)
  /// Client authentication (--authorized-keys): handshakes of unknown keys refused before any message
  /// (a refused operator retries: each retry counts), and how many distinct keys they came from.
  bool clients_authenticated = false;
  long refused_handshakes = 0, refused_keys = 0;
  long dropped_total() const {
    long n = 0;
    for (long d : dropped) n += d;
    return n;
  }
};

/// Robot side: a SUB socket that binds; poll() never blocks and keeps the latest valid command.
class RobotCommandReceiver {
 public:
  /// @param server_keys when set, CURVE server: only publishers that know its public key get through.
  /// @param authorized with server_keys: only publishers whose own key is listed get through
  ///        (stats().refused_handshakes counts the others).
  RobotCommandReceiver(const std::string& address, const LinkLimits& limits,
                       const std::optional<CurveKeys>& server_keys = std::nullopt,
                       const std::optional<AuthorizedKeys>& authorized = std::nullopt);
  ~RobotCommandReceiver();
  /// Drains every message waiting on the socket (non-blocking). Returns true if a new valid command
  /// was accepted.
  bool poll(double now_s);
  /// One message delivered in process instead of by the socket (an operator in the robot's process,
  /// on simulated time: `now_s` is then that clock): the same checks as poll(). True if accepted.
  bool accept(const std::uint8_t* data, std::size_t size, double now_s);
  const std::optional<OperatorCommand>& latest() const { return latest_; }
  /// Local time (system clock, or the `now_s` given to accept()) at which the latest valid command was accepted.
  double latestArrival() const { return latest_arrival_s_; }
  bool emergencyStop() const { return estop_; }
  const LinkStats& stats() const { return stats_; }
  std::string endpoint() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LinkLimits limits_;
  std::optional<OperatorCommand> latest_;
  double latest_arrival_s_ = -1e300;
  bool estop_ = false;
  LinkStats stats_;
};

}  // namespace telewalk::io
