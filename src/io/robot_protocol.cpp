#include "io/robot_protocol.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "io/crc32.hpp"
#include "io/wire.hpp"

namespace telewalk::io {

namespace {

constexpr char kMagic[4] = {'T', 'W', 'R', 'P'};

using wire::get;
using wire::put;

void putHeader(std::uint8_t*& p, RobotMessageType type, std::size_t size, int n, std::uint64_t sequence,
               std::int64_t timestamp_ns) {
  std::memcpy(p, kMagic, 4);
  p += 4;
  put<std::uint16_t>(p, kRobotProtocolVersion);
  put<std::uint16_t>(p, static_cast<std::uint16_t>(type));
  put<std::uint32_t>(p, static_cast<std::uint32_t>(size));
  put<std::uint32_t>(p, static_cast<std::uint32_t>(n));
  put<std::uint64_t>(p, sequence);
  put<std::int64_t>(p, timestamp_ns);
}

void putCrc(std::vector<std::uint8_t>& out) {
  std::uint8_t* p = out.data() + out.size() - 4;
  put<std::uint32_t>(p, crc32(out.data(), out.size() - 4));
}

// Checks everything but the body's values; on success `p` points at offset 16 (sequence).
ProtocolError checkFrame(const std::uint8_t* data, std::size_t size, RobotMessageType type, int n,
                         std::size_t expected_size, std::uint16_t* peer_version) {
  if (size < kProtocolHeaderSize + 4) return ProtocolError::Size;
  if (std::memcmp(data, kMagic, 4) != 0) return ProtocolError::Magic;
  const std::uint8_t* p = data + 4;
  const auto version = get<std::uint16_t>(p);
  if (peer_version) *peer_version = version;
  if (version != kRobotProtocolVersion) return ProtocolError::Version;
  if (get<std::uint16_t>(p) != static_cast<std::uint16_t>(type)) return ProtocolError::Type;
  const auto declared = get<std::uint32_t>(p);
  const auto joints = get<std::uint32_t>(p);
  if (declared != size) return ProtocolError::Size;
  if (joints != static_cast<std::uint32_t>(n)) return ProtocolError::JointCount;
  if (size != expected_size) return ProtocolError::Size;
  const std::uint8_t* c = data + size - 4;
  if (get<std::uint32_t>(c) != crc32(data, size - 4)) return ProtocolError::Checksum;
  return ProtocolError::None;
}

bool allFinite(const std::uint8_t* p, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(get<double>(p))) return false;
  }
  return true;
}

}  // namespace

const char* toString(ProtocolError e) {
  switch (e) {
    case ProtocolError::None: return "none";
    case ProtocolError::Size: return "size";
    case ProtocolError::Magic: return "magic";
    case ProtocolError::Version: return "version";
    case ProtocolError::Type: return "type";
    case ProtocolError::JointCount: return "joint-count";
    case ProtocolError::Checksum: return "checksum";
    case ProtocolError::NonFinite: return "non-finite";
    case ProtocolError::Stale: return "stale";
    case ProtocolError::Future: return "future";
    case ProtocolError::JointLimits: return "joint-limits";
    case ProtocolError::Count: break;
  }
  return "?";
}

std::int64_t monotonicNanoseconds() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void encodeMeasurement(const RobotMeasurement& m, const MeasurementHeader& h, std::vector<std::uint8_t>& out) {
  const int n = static_cast<int>(m.joint_positions.size());
  const std::size_t size = kMeasurementSize(n);
  if (out.size() != size) out.resize(size);
  std::uint8_t* p = out.data();
  putHeader(p, RobotMessageType::Measurement, size, n, h.sequence, h.timestamp_ns);
  put<double>(p, m.time_s);
  const std::uint32_t flags = (h.flags & ~(kFlagGroundTruth | kFlagImu)) | (m.has_ground_truth ? kFlagGroundTruth : 0u) |
                              (m.imu.valid ? kFlagImu : 0u);
  put<std::uint32_t>(p, flags);
  put<std::uint32_t>(p, h.late_references);
  for (int i = 0; i < n; ++i) put<double>(p, m.joint_positions[i]);
  for (int i = 0; i < n; ++i) put<double>(p, i < m.joint_velocities.size() ? m.joint_velocities[i] : 0.0);
  for (int i = 0; i < 6; ++i) put<double>(p, m.left_foot_wrench[i]);
  for (int i = 0; i < 6; ++i) put<double>(p, m.right_foot_wrench[i]);
  for (int i = 0; i < 3; ++i) put<double>(p, m.true_X_WB.translation()[i]);
  const Eigen::Quaterniond q(m.true_X_WB.linear());
  put<double>(p, q.w());
  put<double>(p, q.x());
  put<double>(p, q.y());
  put<double>(p, q.z());
  put<double>(p, m.imu.time_s);
  put<double>(p, m.imu.orientation_WB.w());
  put<double>(p, m.imu.orientation_WB.x());
  put<double>(p, m.imu.orientation_WB.y());
  put<double>(p, m.imu.orientation_WB.z());
  for (int i = 0; i < 3; ++i) put<double>(p, m.imu.angular_velocity_B[i]);
  for (int i = 0; i < 3; ++i) put<double>(p, m.imu.specific_force_B[i]);
  putCrc(out);
}

void encodeReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref, const ReferenceHeader& h,
                      std::vector<std::uint8_t>& out) {
  const int n = static_cast<int>(q_ref.size());
  const std::size_t size = kReferenceSize(n);
  if (out.size() != size) out.resize(size);
  std::uint8_t* p = out.data();
  putHeader(p, RobotMessageType::References, size, n, h.measurement_sequence, h.timestamp_ns);
  put<std::int64_t>(p, h.measurement_timestamp_ns);
  put<std::uint32_t>(p, h.flags);
  put<std::uint32_t>(p, 0);
  for (int i = 0; i < n; ++i) put<double>(p, q_ref[i]);
  putCrc(out);
}

ProtocolError decodeMeasurement(const std::uint8_t* data, std::size_t size, int n, RobotMeasurement& m,
                                MeasurementHeader& h, std::uint16_t* peer_version) {
  if (const ProtocolError e = checkFrame(data, size, RobotMessageType::Measurement, n, kMeasurementSize(n), peer_version);
      e != ProtocolError::None)
    return e;
  // Robot time (offset 32) and the body (from 48) are doubles; all must be finite.
  if (!allFinite(data + 32, 1) || !allFinite(data + kProtocolHeaderSize, (size - 4 - kProtocolHeaderSize) / 8))
    return ProtocolError::NonFinite;
  const std::uint8_t* p = data + 16;
  h.sequence = get<std::uint64_t>(p);
  h.timestamp_ns = get<std::int64_t>(p);
  m.time_s = get<double>(p);
  h.flags = get<std::uint32_t>(p);
  h.late_references = get<std::uint32_t>(p);
  for (int i = 0; i < n; ++i) m.joint_positions[i] = get<double>(p);
  for (int i = 0; i < n; ++i) m.joint_velocities[i] = get<double>(p);
  for (int i = 0; i < 6; ++i) m.left_foot_wrench[i] = get<double>(p);
  for (int i = 0; i < 6; ++i) m.right_foot_wrench[i] = get<double>(p);
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) t[i] = get<double>(p);
  double qv[4];
  for (double& x : qv) x = get<double>(p);
  m.has_ground_truth = (h.flags & kFlagGroundTruth) != 0;
  if (m.has_ground_truth) {
    const Eigen::Quaterniond q(qv[0], qv[1], qv[2], qv[3]);
    m.true_X_WB.setIdentity();
    m.true_X_WB.translation() = t;
    if (q.norm() > 0.5) m.true_X_WB.linear() = q.normalized().toRotationMatrix();
  }
  double iv[11];
  for (double& x : iv) x = get<double>(p);
  const Eigen::Quaterniond q_imu(iv[1], iv[2], iv[3], iv[4]);
  // An IMU sample with a degenerate orientation is not a sample.
  m.imu.valid = (h.flags & kFlagImu) != 0 && q_imu.norm() > 0.5;
  m.imu.time_s = iv[0];
  m.imu.orientation_WB = m.imu.valid ? q_imu.normalized() : Eigen::Quaterniond::Identity();
  m.imu.angular_velocity_B = Eigen::Vector3d(iv[5], iv[6], iv[7]);
  m.imu.specific_force_B = Eigen::Vector3d(iv[8], iv[9], iv[10]);
  return ProtocolError::None;
}

ProtocolError decodeReferences(const std::uint8_t* data, std::size_t size, int n, Eigen::Ref<Eigen::VectorXd> q_ref,
                               ReferenceHeader& h, std::uint16_t* peer_version) {
  if (const ProtocolError e = checkFrame(data, size, RobotMessageType::References, n, kReferenceSize(n), peer_version);
      e != ProtocolError::None)
    return e;
  if (!allFinite(data + kProtocolHeaderSize, static_cast<std::size_t>(n))) return ProtocolError::NonFinite;
  const std::uint8_t* p = data + 16;
  h.measurement_sequence = get<std::uint64_t>(p);
  h.timestamp_ns = get<std::int64_t>(p);
  h.measurement_timestamp_ns = get<std::int64_t>(p);
  h.flags = get<std::uint32_t>(p);
  p += 4;
  for (int i = 0; i < n; ++i) q_ref[i] = get<double>(p);
  return ProtocolError::None;
}

std::string referenceAddress(const std::string& address) {
  const auto colon = address.rfind(':');
  if (address.rfind("tcp://", 0) != 0 || colon == std::string::npos || colon < 6)
    throw std::invalid_argument("robot address '" + address + "': expected tcp://host:port");
  const std::string port = address.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("robot address '" + address + "': the port must be a number");
  const int p = std::stoi(port);
  if (p <= 0 || p >= 65535)
    throw std::invalid_argument("robot address '" + address + "': the port must be in [1, 65534] (P+1 carries the references)");
  return address.substr(0, colon + 1) + std::to_string(p + 1);
}

}  // namespace telewalk::io
