#include "io/robot_state_link.hpp"

#include <cmath>
#include <cstring>
#include <zmq.hpp>

#include "io/crc32.hpp"
#include "io/robot_protocol.hpp"
#include "io/wire.hpp"

namespace telewalk::io {

namespace {
constexpr char kMagic[4] = {'T', 'W', 'R', 'S'};
using wire::get;
using wire::put;
}  // namespace

const char* toString(RobotSafety s) {
  switch (s) {
    case RobotSafety::Ok: return "ok";
    case RobotSafety::LinkTimeout: return "link-timeout-stop";
    case RobotSafety::EmergencyStop: return "emergency-stop";
    case RobotSafety::Fallen: return "fallen";
  }
  return "?";
}

void encodeRobotState(const RobotState& s, std::vector<std::uint8_t>& out) {
  const int n = static_cast<int>(s.joint_positions.size());
  const std::size_t size = kRobotStateSize(n);
  if (out.size() != size) out.resize(size);
  std::uint8_t* p = out.data();
  std::memcpy(p, kMagic, 4);
  p += 4;
  put<std::uint16_t>(p, kRobotStateVersion);
  put<std::uint8_t>(p, static_cast<std::uint8_t>(s.safety));
  put<std::uint8_t>(p, static_cast<std::uint8_t>((s.contact[0] ? 1 : 0) | (s.contact[1] ? 2 : 0)));
  put<std::uint32_t>(p, static_cast<std::uint32_t>(size));
  put<std::uint32_t>(p, static_cast<std::uint32_t>(n));
  put<std::uint64_t>(p, s.session);
  put<std::uint64_t>(p, s.sequence);
  put<double>(p, s.command_timestamp_s);
  put<double>(p, s.timestamp_s);
  put<double>(p, s.robot_time_s);
  for (int i = 0; i < 3; ++i) put<double>(p, s.X_WB.translation()[i]);
  const Eigen::Quaterniond q(s.X_WB.linear());
  put<double>(p, q.w());
  put<double>(p, q.x());
  put<double>(p, q.y());
  put<double>(p, q.z());
  put<std::uint64_t>(p, s.received);
  put<std::uint64_t>(p, s.accepted);
  put<std::uint64_t>(p, s.dropped);
  std::memset(p, 0, 12);
  p += 12;
  for (int i = 0; i < n; ++i) put<double>(p, s.joint_positions[i]);
  put<std::uint32_t>(p, crc32(out.data(), size - 4));
}

bool decodeRobotState(const std::uint8_t* data, std::size_t size, RobotState& out) {
  if (size < kRobotStateSize(0) || std::memcmp(data, kMagic, 4) != 0) return false;
  const std::uint8_t* p = data + 4;
  if (get<std::uint16_t>(p) != kRobotStateVersion) return false;
  const auto safety = get<std::uint8_t>(p);
  const auto contacts = get<std::uint8_t>(p);
  const auto declared = get<std::uint32_t>(p);
  const auto n = get<std::uint32_t>(p);
  if (safety > 3 || contacts > 3 || declared != size || n > static_cast<std::uint32_t>(kMaxProtocolJoints) ||
      size != kRobotStateSize(static_cast<int>(n)))
    return false;
  {
    const std::uint8_t* c = data + size - 4;
    if (get<std::uint32_t>(c) != crc32(data, size - 4)) return false;
  }
  RobotState s;
  s.safety = static_cast<RobotSafety>(safety);
  s.contact[0] = (contacts & 1) != 0;
  s.contact[1] = (contacts & 2) != 0;
  s.session = get<std::uint64_t>(p);
  s.sequence = get<std::uint64_t>(p);
  double v[3 + 7];
  for (double& x : v) x = get<double>(p);
  s.received = get<std::uint64_t>(p);
  s.accepted = get<std::uint64_t>(p);
  s.dropped = get<std::uint64_t>(p);
  p += 12;
  s.joint_positions.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) s.joint_positions[i] = get<double>(p);
  for (double x : v)
    if (!std::isfinite(x)) return false;
  if (!s.joint_positions.allFinite()) return false;
  s.command_timestamp_s = v[0];
  s.timestamp_s = v[1];
  s.robot_time_s = v[2];
  const Eigen::Quaterniond q(v[6], v[7], v[8], v[9]);
  if (std::abs(q.norm() - 1.0) > 1e-3) return false;
  s.X_WB.setIdentity();
  s.X_WB.translation() << v[3], v[4], v[5];
  s.X_WB.linear() = q.normalized().toRotationMatrix();
  out = std::move(s);
  return true;
}

std::string robotStateAddress(const std::string& command_address) { return referenceAddress(command_address); }

struct RobotStatePublisher::Impl {
  zmq::context_t ctx{1};
  std::unique_ptr<CurveAuthenticator> auth;  // between the context and the socket: see CurveAuthenticator
  zmq::socket_t socket{ctx, zmq::socket_type::pub};
};

RobotStatePublisher::RobotStatePublisher(const std::string& command_address, int n_joints,
                                         const std::optional<CurveKeys>& server_keys,
                                         const std::optional<AuthorizedKeys>& authorized)
    : impl_(std::make_unique<Impl>()) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::sndhwm, 10);
  if (authorized && server_keys) impl_->auth = std::make_unique<CurveAuthenticator>(impl_->ctx, *authorized);
  if (server_keys) {
    impl_->socket.set(zmq::sockopt::curve_server, 1);
    impl_->socket.set(zmq::sockopt::curve_secretkey, server_keys->secret_key);
  }
  impl_->socket.bind(robotStateAddress(command_address));
  buf_.resize(kRobotStateSize(n_joints));
}

RobotStatePublisher::~RobotStatePublisher() = default;

void RobotStatePublisher::publish(const RobotState& s) {
  encodeRobotState(s, buf_);
  impl_->socket.send(zmq::const_buffer(buf_.data(), buf_.size()), zmq::send_flags::dontwait);
  ++published_;
}

struct RobotStateReceiver::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t socket{ctx, zmq::socket_type::sub};
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(kRobotStateSize(kMaxProtocolJoints) + 64);
};

RobotStateReceiver::RobotStateReceiver(const std::string& command_address, const std::string& server_public_key,
                                       const std::optional<CurveKeys>& client_keys)
    : impl_(std::make_unique<Impl>()) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  if (!server_public_key.empty()) {
    const CurveKeys mine = client_keys ? *client_keys : CurveKeys::generate();
    impl_->socket.set(zmq::sockopt::curve_serverkey, server_public_key);
    impl_->socket.set(zmq::sockopt::curve_publickey, mine.public_key);
    impl_->socket.set(zmq::sockopt::curve_secretkey, mine.secret_key);
  }
  impl_->socket.set(zmq::sockopt::subscribe, "");
  impl_->socket.connect(robotStateAddress(command_address));
}

RobotStateReceiver::~RobotStateReceiver() = default;

void RobotStateReceiver::poll(double now_s) {
  for (int k = 0; k < 1000; ++k) {
    const auto r = impl_->socket.recv(zmq::mutable_buffer(impl_->buf.data(), impl_->buf.size()), zmq::recv_flags::dontwait);
    if (!r) break;
    RobotState s;
    if (!decodeRobotState(impl_->buf.data(), r->size, s)) {
      ++refused_;
      continue;
    }
    ++received_;
    const bool newly_confirmed = s.sequence > 0 && (!latest_ || s.session != latest_->session || s.sequence != latest_->sequence);
    if (newly_confirmed) rtt_ms_.push_back(1e3 * (now_s - s.command_timestamp_s));
    latest_ = std::move(s);
  }
}

}  // namespace telewalk::io
