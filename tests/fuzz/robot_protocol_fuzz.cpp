// libFuzzer target: the robot protocol's decoders (what a controller reads from a robot, and a robot
// from a controller). Input: one control byte, then the message. Control bit 0: the harness writes a
// correct CRC-32 first (to explore past the checksum); bit 1: decode as references (else as a
// measurement); bits 2-7: the joint count n expected. Whatever the bytes, a decoder either refuses the
// message and leaves its outputs untouched, or fills them with finite values only.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "io/crc32.hpp"
#include "io/robot_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace telewalk::io;
  if (size == 0) return 0;
  const int n = data[0] >> 2;
  const bool references = (data[0] & 2) != 0;
  std::vector<std::uint8_t> msg(data + 1, data + size);
  if ((data[0] & 1) != 0 && msg.size() >= 4) {
    const std::uint32_t crc = crc32(msg.data(), msg.size() - 4);
    std::memcpy(msg.data() + msg.size() - 4, &crc, 4);
  }
  if (references) {
    Eigen::VectorXd q = Eigen::VectorXd::Constant(n, -123.0);
    ReferenceHeader h;
    const ProtocolError e = decodeReferences(msg.data(), msg.size(), n, q, h);
    if (e != ProtocolError::None) {
      if (!(q.array() == -123.0).all()) std::abort();  // refused but written
      return 0;
    }
    if (!q.allFinite()) std::abort();
    return 0;
  }
  RobotMeasurement m;
  m.time_s = -123;
  m.joint_positions = Eigen::VectorXd::Constant(n, -123.0);
  m.joint_velocities = Eigen::VectorXd::Constant(n, -123.0);
  MeasurementHeader h;
  const ProtocolError e = decodeMeasurement(msg.data(), msg.size(), n, m, h);
  if (e != ProtocolError::None) {
    if (m.time_s != -123 || !(m.joint_positions.array() == -123.0).all()) std::abort();
    return 0;
  }
  const bool finite = std::isfinite(m.time_s) && m.joint_positions.allFinite() && m.joint_velocities.allFinite() &&
                      m.left_foot_wrench.allFinite() && m.right_foot_wrench.allFinite() &&
                      m.true_X_WB.matrix().allFinite() && m.imu.angular_velocity_B.allFinite() &&
                      m.imu.specific_force_B.allFinite() && m.imu.orientation_WB.coeffs().allFinite();
  if (!finite) std::abort();
  // A ground-truth rotation, when present, is a rotation.
  if (m.has_ground_truth && (m.true_X_WB.linear() * m.true_X_WB.linear().transpose() - Eigen::Matrix3d::Identity())
                                    .norm() > 1e-6 &&
      m.true_X_WB.linear() != Eigen::Matrix3d::Identity())
    std::abort();
  return 0;
}
