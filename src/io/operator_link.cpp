#include "io/operator_link.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <zmq.hpp>

#include "io/crc32.hpp"
#include "io/wire.hpp"

namespace telewalk::io {

namespace {

constexpr char kMagic[4] = {'T', 'W', 'O', 'P'};
constexpr std::size_t kPayload = kMessageSize - 4;

using wire::get;
using wire::put;

void putPose(std::uint8_t*& p, const Eigen::Isometry3d& X) {
  for (int i = 0; i < 3; ++i) put(p, X.translation()[i]);
  const Eigen::Quaterniond q(X.linear());
  put(p, q.w());
  put(p, q.x());
  put(p, q.y());
  put(p, q.z());
}

}  // namespace

const char* toString(DropReason r) {
  switch (r) {
    case DropReason::Size: return "size";
    case DropReason::Magic: return "magic";
    case DropReason::Version: return "version";
    case DropReason::Checksum: return "checksum";
    case DropReason::Type: return "type";
    case DropReason::NonFinite: return "non-finite";
    case DropReason::OutOfRange: return "out-of-range";
    case DropReason::Stale: return "stale";
    case DropReason::OutOfOrder: return "out-of-order";
    case DropReason::OldSession: return "old-session";
    default: return "?";
  }
}

std::uint64_t makeSessionId(double start_s, std::uint64_t random) {
  const auto us = static_cast<std::uint64_t>(std::max(0.0, start_s) * 1e6);
  return (us << kSessionRandomBits) | (random & ((std::uint64_t{1} << kSessionRandomBits) - 1));
}

double sessionStartSeconds(std::uint64_t session) {
  return static_cast<double>(session >> kSessionRandomBits) * 1e-6;
}

double systemClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void encode(const OperatorCommand& c, MessageBuffer& out) {
  std::uint8_t* p = out.data();
  std::memcpy(p, kMagic, 4);
  p += 4;
  put(p, kLinkVersion);
  put(p, static_cast<std::uint16_t>(c.type));
  put(p, c.session);
  put(p, c.sequence);
  put(p, c.timestamp_s);
  put(p, c.user_speed_mps);
  put(p, c.user_yaw_rad);
  putPose(p, c.H_T_left_hand);
  putPose(p, c.H_T_right_hand);
  put(p, c.head.w());
  put(p, c.head.x());
  put(p, c.head.y());
  put(p, c.head.z());
  put(p, crc32(out.data(), kPayload));
}

std::optional<DropReason> decode(const std::uint8_t* data, std::size_t size, const LinkLimits& limits, double now_s,
                                 OperatorCommand& out) {
  static_assert(kMessageSize == 32 + 8 * (2 + 7 + 7 + 4) + 4, "the layout in operator_link.hpp");
  if (size != kMessageSize) return DropReason::Size;
  if (std::memcmp(data, kMagic, 4) != 0) return DropReason::Magic;
  const std::uint8_t* p = data + 4;
  if (get<std::uint16_t>(p) != kLinkVersion) return DropReason::Version;
  {
    const std::uint8_t* q = data + kPayload;
    if (get<std::uint32_t>(q) != crc32(data, kPayload)) return DropReason::Checksum;
  }
  const auto type = get<std::uint16_t>(p);
  if (type != 1 && type != 2) return DropReason::Type;
  OperatorCommand c;
  c.type = static_cast<OperatorMessageType>(type);
  c.session = get<std::uint64_t>(p);
  c.sequence = get<std::uint64_t>(p);
  double v[2 + 7 + 7 + 4];  // treadmill (2), left hand (7), right hand (7), head quaternion (4)
  c.timestamp_s = get<double>(p);
  for (double& x : v) x = get<double>(p);
  if (!std::isfinite(c.timestamp_s)) return DropReason::NonFinite;
  for (double x : v)
    if (!std::isfinite(x)) return DropReason::NonFinite;
  c.user_speed_mps = v[0];
  c.user_yaw_rad = v[1];
  if (c.user_speed_mps < 0 || c.user_speed_mps > limits.max_user_speed_mps || std::abs(c.user_yaw_rad) > 1e3)
    return DropReason::OutOfRange;
  auto pose = [&](const double* d, Eigen::Isometry3d& X) {
    const Eigen::Quaterniond q(d[3], d[4], d[5], d[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) return false;
    const Eigen::Vector3d t(d[0], d[1], d[2]);
    if (t.norm() > limits.max_hand_distance_m) return false;
    X = Eigen::Isometry3d::Identity();
    X.linear() = q.normalized().toRotationMatrix();
    X.translation() = t;
    return true;
  };
  if (!pose(v + 2, c.H_T_left_hand) || !pose(v + 9, c.H_T_right_hand)) return DropReason::OutOfRange;
  c.head = Eigen::Quaterniond(v[16], v[17], v[18], v[19]);
  if (std::abs(c.head.norm() - 1.0) > 1e-3) return DropReason::OutOfRange;
  c.head.normalize();
  if (c.timestamp_s > now_s + limits.max_future_s) return DropReason::OutOfRange;
  if (sessionStartSeconds(c.session) > now_s + limits.max_future_s) return DropReason::OutOfRange;
  if (now_s - c.timestamp_s > limits.max_age_s) return DropReason::Stale;
  out = c;
  return std::nullopt;
}

// --- sockets ----------------------------------------------------------------------------------------
struct OperatorPublisher::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t socket{ctx, zmq::socket_type::pub};
};

OperatorPublisher::OperatorPublisher(const std::string& address, const std::string& server_public_key,
                                     const std::optional<CurveKeys>& client_keys)
    : impl_(std::make_unique<Impl>()) {
  std::random_device rd;
  session_ = makeSessionId(systemClockSeconds(), rd());
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::sndhwm, 100);
  if (!server_public_key.empty()) {
    const CurveKeys mine = client_keys ? *client_keys : CurveKeys::generate();
    impl_->socket.set(zmq::sockopt::curve_serverkey, server_public_key);
    impl_->socket.set(zmq::sockopt::curve_publickey, mine.public_key);
    impl_->socket.set(zmq::sockopt::curve_secretkey, mine.secret_key);
  }
  impl_->socket.connect(address);
}

OperatorPublisher::~OperatorPublisher() = default;

void OperatorPublisher::publish(const OperatorCommand& c) {
  MessageBuffer buf;
  encode(c, buf);
  publishRaw(buf.data(), buf.size());
}

void OperatorPublisher::publishRaw(const void* data, std::size_t size) {
  impl_->socket.send(zmq::const_buffer(data, size), zmq::send_flags::dontwait);
}

struct RobotCommandReceiver::Impl {
  zmq::context_t ctx{1};
  std::unique_ptr<CurveAuthenticator> auth;  // between the context and the socket: see CurveAuthenticator
  zmq::socket_t socket{ctx, zmq::socket_type::sub};
  std::array<std::uint8_t, 2 * kMessageSize> buf{};
};

RobotCommandReceiver::RobotCommandReceiver(const std::string& address, const LinkLimits& limits,
                                           const std::optional<CurveKeys>& server_keys,
                                           const std::optional<AuthorizedKeys>& authorized)
    : impl_(std::make_unique<Impl>()), limits_(limits) {
  if (authorized && !server_keys)
    throw std::invalid_argument("operator link: authorized keys need the robot's CURVE key pair (--key-file)");
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::rcvhwm, 1000);
  if (authorized) {
    impl_->auth = std::make_unique<CurveAuthenticator>(impl_->ctx, *authorized);
    stats_.clients_authenticated = true;
  }
  if (server_keys) {
    impl_->socket.set(zmq::sockopt::curve_server, 1);
    impl_->socket.set(zmq::sockopt::curve_secretkey, server_keys->secret_key);
  }
  impl_->socket.set(zmq::sockopt::subscribe, "");
  impl_->socket.bind(address);
}

RobotCommandReceiver::~RobotCommandReceiver() = default;

std::string RobotCommandReceiver::endpoint() const { return impl_->socket.get(zmq::sockopt::last_endpoint); }

bool RobotCommandReceiver::poll(double now_s) {
  if (impl_->auth) {  // the handler thread's counters (atomics: no lock in the control loop)
    stats_.refused_handshakes = impl_->auth->handshakesRefused();
    stats_.refused_keys = impl_->auth->refusedKeys();
  }
  bool fresh = false;
  for (int k = 0; k < 10000; ++k) {  // bounded: a flood cannot keep the control loop here
    const auto r = impl_->socket.recv(zmq::mutable_buffer(impl_->buf.data(), impl_->buf.size()), zmq::recv_flags::dontwait);
    if (!r) break;
    // A truncated read (message larger than the buffer) reports the true size: it fails the size check.
    fresh = accept(impl_->buf.data(), r->size, now_s) || fresh;
  }
  return fresh;
}

bool RobotCommandReceiver::accept(const std::uint8_t* data, std::size_t size, double now_s) {
  ++stats_.received;
  OperatorCommand c;
  auto reason = decode(data, size, limits_, now_s, c);
  if (!reason && latest_ && c.session < latest_->session) reason = DropReason::OldSession;
  if (!reason && latest_ && c.session == latest_->session && c.sequence <= latest_->sequence)
    reason = DropReason::OutOfOrder;
  if (reason) {
    ++stats_.dropped[static_cast<std::size_t>(*reason)];
    return false;
  }
  if (!latest_ || c.session > latest_->session) ++stats_.sessions;
  if (c.type == OperatorMessageType::EmergencyStop) estop_ = true;
  latest_ = c;
  latest_arrival_s_ = now_s;
  ++stats_.accepted;
  return true;
}

}  // namespace telewalk::io
