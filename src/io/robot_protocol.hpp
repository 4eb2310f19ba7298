#pragma once
// The controller <-> robot protocol: what crosses the process boundary between the walking controller
// (`telewalk walk|robot --connect`) and a robot (`telewalk plant --serve`, or a thin adapter on a real
// robot: a YARP device, a ROS 2 node). docs/robot_protocol.md describes the same layout for adapter
// writers.
//
// Transport: ZeroMQ PUB/SUB over TCP, one message per ZeroMQ frame, no broker. The robot binds two
// sockets: measurements are published on ADDRESS (tcp://host:P), references are received on port P+1
// of the same host. The controller connects to both. Both subscribers keep only the newest message
// (ZMQ_CONFLATE): a late message is never worth more than the next one.
//
// Every message: little-endian, a 48-byte header, a body, then a CRC-32 (IEEE 802.3) of every byte
// before it.
//   offset size  field
//   0      4     magic "TWRP"
//   4      2     protocol version (kRobotProtocolVersion); a peer with another version is an error, not
//                a message to skip
//   6      2     type: 1 measurement (robot -> controller), 2 joint references (controller -> robot)
//   8      4     message size in bytes, CRC included
//   12     4     joint count n (the robot's controlled joints, in the order of its description)
//   16     8     sequence: measurement: the robot's cycle counter (from 1, +1 per cycle);
//                references: the sequence of the measurement they were computed from
//   24     8     sender's timestamp [ns], its own monotonic clock, at sending
//   32     8     measurement: robot time [s]; references: the measurement's timestamp [ns] (echoed, so the
//                robot measures measurement-to-reference latency on its own clock)
//   40     4     flags (below)
//   44     4     measurement: late references, the robot's count of cycles it integrated on the previous
//                references because the answer to its measurement came late or not at all (uint32,
//                saturating; since protocol version 2); references: reserved, 0
//   48     ...   body
// Measurement body (n joints), kMeasurementSize(n) = 48 + 16 n + 96 + 56 + 88 + 4 bytes:
//   48           joint positions [rad], n doubles
//   48 + 8n      joint velocities [rad/s], n doubles
//   48 + 16n     left foot wrench (force [N], torque [N m]) by the ground on the foot, sole frame, 6 doubles
//   96 + 16n     right foot wrench, 6 doubles
//   144 + 16n    true base pose (evaluation only; valid with kFlagGroundTruth): position [m] x y z,
//                orientation quaternion w x y z, 7 doubles
//   200 + 16n    IMU (valid with kFlagImu): sample time [s] (robot clock; a slower IMU repeats samples),
//                orientation quaternion w x y z of the base in the world, angular velocity [rad/s] and
//                specific force (a - g) [m/s^2] in the base frame, 11 doubles
//   288 + 16n    CRC-32
// Reference body, kReferenceSize(n) = 48 + 8 n + 4 bytes:
//   48           joint position references [rad], n doubles
//   48 + 8n      CRC-32
// Flags, measurement: bit 0 ground truth valid, bit 1 the robot has fallen (its own detector), bit 2
// IMU valid, bit 3 the robot has lost its controller and holds the last references.
// Flags, references: bit 0 hold (the controller has no fresh measurement; the references repeat the
// last ones).
// Non-finite values anywhere are an error (the message is dropped), as are a wrong joint count,
// size, magic, type or CRC.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/robot_interface.hpp"

namespace telewalk::io {

inline constexpr std::uint16_t kRobotProtocolVersion = 2;  // 2: offset 44 of measurements counts late references
inline constexpr std::size_t kProtocolHeaderSize = 48;
inline constexpr int kMaxProtocolJoints = 256;

enum class RobotMessageType : std::uint16_t { Measurement = 1, References = 2 };

inline constexpr std::uint32_t kFlagGroundTruth = 1u << 0;
inline constexpr std::uint32_t kFlagFallen = 1u << 1;
inline constexpr std::uint32_t kFlagImu = 1u << 2;
inline constexpr std::uint32_t kFlagControllerLost = 1u << 3;
inline constexpr std::uint32_t kFlagHold = 1u << 0;

constexpr std::size_t kMeasurementSize(int n) { return kProtocolHeaderSize + 16 * static_cast<std::size_t>(n) + 96 + 56 + 88 + 4; }
constexpr std::size_t kReferenceSize(int n) { return kProtocolHeaderSize + 8 * static_cast<std::size_t>(n) + 4; }

/// Why a message was refused. The decoders give None..NonFinite; the links add what a well-formed
/// message can still be refused for: Stale (older than the last one taken), Future (references to a
/// measurement the robot has not published yet) and JointLimits (a reference outside its joint's
/// limits by more than kReferenceLimitSlack_rad).
enum class ProtocolError { None, Size, Magic, Version, Type, JointCount, Checksum, NonFinite, Stale, Future, JointLimits, Count };
const char* toString(ProtocolError e);

/// A measurement message's header fields besides the RobotMeasurement itself. The encoder sets the
/// ground-truth and IMU bits from the measurement (has_ground_truth, imu.valid); the others are the
/// caller's.
struct MeasurementHeader {
  std::uint64_t sequence = 0;
  std::int64_t timestamp_ns = 0;
  std::uint32_t flags = 0;
  std::uint32_t late_references = 0;  ///< cycles the robot ran on the previous references (offset 44)
};

struct ReferenceHeader {
  std::uint64_t measurement_sequence = 0;
  std::int64_t timestamp_ns = 0;
  std::int64_t measurement_timestamp_ns = 0;
  std::uint32_t flags = 0;
};

/// Encoders write into `out` (resized once to the message size; no allocation when it already has it).
void encodeMeasurement(const RobotMeasurement& m, const MeasurementHeader& h, std::vector<std::uint8_t>& out);
void encodeReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref, const ReferenceHeader& h,
                      std::vector<std::uint8_t>& out);

/// Decoders check size, magic, version, type, joint count `n`, CRC and finiteness before they touch
/// `m` / `q_ref` (preallocated to n); on error the outputs are unchanged. `peer_version` receives the
/// version field when the magic was right (to name it in a version-mismatch error).
ProtocolError decodeMeasurement(const std::uint8_t* data, std::size_t size, int n, RobotMeasurement& m,
                                MeasurementHeader& h, std::uint16_t* peer_version = nullptr);
ProtocolError decodeReferences(const std::uint8_t* data, std::size_t size, int n, Eigen::Ref<Eigen::VectorXd> q_ref,
                               ReferenceHeader& h, std::uint16_t* peer_version = nullptr);

/// Monotonic clock [ns] (steady_clock), the protocol's timestamps.
std::int64_t monotonicNanoseconds();

/// tcp://host:P -> tcp://host:(P+1), the reference socket's address. Throws std::invalid_argument on an
/// address that is not tcp://host:port with a numeric port below 65535.
std::string referenceAddress(const std::string& measurement_address);

/// Per-reason counts of refused messages, and totals.
struct ProtocolStats {
  long received = 0, accepted = 0;  ///< every received message is accepted or refused under one reason
  long clamped = 0;                 ///< accepted references clamped into the joint limits (within the slack)
  std::array<long, static_cast<std::size_t>(ProtocolError::Count)> refused{};
  /// Robot side with authorized keys: controller handshakes refused for an unknown key (each retry
  /// counts; no message of theirs is received), and from how many distinct keys.
  long refused_handshakes = 0, refused_keys = 0;
  long refusedTotal() const {
    long n = 0;
    for (long r : refused) n += r;
    return n;
  }
};

}  // namespace telewalk::io
