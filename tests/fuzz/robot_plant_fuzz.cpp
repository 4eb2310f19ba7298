// libFuzzer target: the robot protocol's plant side as a whole (RobotServerLink::accept: decode, then
// the judgement against the last published measurement and the joint limits), over a sequence of
// steps taken from the input: publish a measurement, deliver raw bytes, or deliver a well-formed
// reference message (correct CRC) answering a measurement offset from the last published one.
// Whatever the sequence: every received message is taken or counted under one reason, and the
// references kept are finite, within the limits, and answer a measurement that was published, never
// an older one than before.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "io/robot_link.hpp"
#include "io/robot_protocol.hpp"
#include "../support/free_port.hpp"

namespace {

constexpr int kN = 6;

telewalk::io::RobotServerLink& link() {
  static std::unique_ptr<telewalk::io::RobotServerLink> l = [] {
    auto s = std::make_unique<telewalk::io::RobotServerLink>(telewalk::testing::freeLoopbackAddress(), kN);
    s->setJointLimits(Eigen::VectorXd::Constant(kN, -1.5), Eigen::VectorXd::Constant(kN, 2.0));
    return s;
  }();
  return *l;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace telewalk::io;
  RobotServerLink& server = link();
  static std::uint64_t published = 0;
  RobotMeasurement m;
  m.joint_positions = Eigen::VectorXd::Zero(kN);
  m.joint_velocities = Eigen::VectorXd::Zero(kN);
  std::vector<std::uint8_t> msg;
  std::size_t at = 0;
  for (int step = 0; step < 64 && at < size; ++step) {
    const std::uint8_t op = data[at++];
    const std::uint64_t kept_before = server.lastHeader().measurement_sequence;
    if (op % 3 == 0) {
      MeasurementHeader h;
      server.publish(m, h);
      published = h.sequence;
    } else if (op % 3 == 1) {
      const std::size_t n = std::min<std::size_t>(size - at, op);
      server.accept(data + at, n);
      at += n;
    } else {
      ReferenceHeader h;
      const int delta = static_cast<int>(op >> 2) - 32;  // -32 .. 31 around the last published
      h.measurement_sequence = static_cast<std::uint64_t>(std::max<std::int64_t>(0, static_cast<std::int64_t>(published) + delta));
      Eigen::VectorXd q(kN);
      for (int j = 0; j < kN; ++j) {
        double v = 0;
        if (at + 8 <= size) {
          std::memcpy(&v, data + at, 8);
          at += 8;
        }
        q[j] = v;
      }
      if (q.allFinite()) {
        encodeReferences(q, h, msg);
        server.accept(msg.data(), msg.size());
      }
    }
    const ProtocolStats& st = server.stats();
    if (st.received != st.accepted + st.refusedTotal()) std::abort();  // a message counted nowhere
    const Eigen::VectorXd& q = server.references();
    if (!q.allFinite() || (q.array() < -1.5).any() || (q.array() > 2.0).any()) std::abort();
    const std::uint64_t kept = server.lastHeader().measurement_sequence;
    if (kept > published || kept < kept_before) std::abort();  // future, or older than before
  }
  return 0;
}
