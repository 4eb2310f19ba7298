#include "io/robot_link.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <zmq.hpp>

namespace telewalk::io {

namespace {

void configureSubscriber(zmq::socket_t& s) {
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::conflate, 1);  // only the newest message matters
  s.set(zmq::sockopt::subscribe, "");
}

void configurePublisher(zmq::socket_t& s) {
  s.set(zmq::sockopt::linger, 0);
  // Not 4: libzmq counts a message as queued until the subscriber's credit update comes back, and at
  // 1 kHz (or back to back) a mark of 4 made the sender drop one message in five (the receivers saw gaps only)
  // (bench_link: 983 of 5000 cycles unanswered at 1 kHz with 4, 0 with 1000). The subscriber keeps
  // only the newest (conflate), so a deeper queue delays nothing.
  s.set(zmq::sockopt::sndhwm, 1000);
}

// Before bind/connect: CURVE options act on the connections made afterwards.
void makeCurveServer(zmq::socket_t& s, const CurveKeys& keys) {
  s.set(zmq::sockopt::curve_server, 1);
  s.set(zmq::sockopt::curve_secretkey, keys.secret_key);
}

void makeCurveClient(zmq::socket_t& s, const std::string& server_public_key, const CurveKeys& mine) {
  s.set(zmq::sockopt::curve_serverkey, server_public_key);
  s.set(zmq::sockopt::curve_publickey, mine.public_key);
  s.set(zmq::sockopt::curve_secretkey, mine.secret_key);
}

}  // namespace

// --- robot side ------------------------------------------------------------------------------------
struct RobotServerLink::Impl {
  zmq::context_t ctx{1};
  std::unique_ptr<CurveAuthenticator> auth;  // between the context and the sockets: see CurveAuthenticator
  zmq::socket_t pub{ctx, zmq::socket_type::pub};
  zmq::socket_t sub{ctx, zmq::socket_type::sub};
};

RobotServerLink::RobotServerLink(const std::string& address, int n_joints, const RobotLinkSecurity& security)
    : impl_(std::make_unique<Impl>()), n_(n_joints), q_ref_(Eigen::VectorXd::Zero(n_joints)),
      scratch_(Eigen::VectorXd::Zero(n_joints)),
      lower_(Eigen::VectorXd::Constant(n_joints, -std::numeric_limits<double>::infinity())),
      upper_(Eigen::VectorXd::Constant(n_joints, std::numeric_limits<double>::infinity())) {
  const std::string ref_address = referenceAddress(address);
  configurePublisher(impl_->pub);
  configureSubscriber(impl_->sub);
  if (security.authorized && !security.keys)
    throw std::invalid_argument("robot link: authorized keys need the robot's CURVE key pair");
  // One handler for the context: a controller's two connections (measurements, references) are each
  // authenticated, so an unknown key neither reads the robot nor commands it.
  if (security.authorized) impl_->auth = std::make_unique<CurveAuthenticator>(impl_->ctx, *security.authorized);
  if (security.keys) {
    makeCurveServer(impl_->pub, *security.keys);
    makeCurveServer(impl_->sub, *security.keys);
  }
  impl_->pub.bind(address);
  impl_->sub.bind(ref_address);
  out_.resize(kMeasurementSize(n_joints));
  in_.resize(kReferenceSize(n_joints) + 64);  // larger messages are reported truncated: a size error
}

RobotServerLink::~RobotServerLink() = default;

void RobotServerLink::setJointLimits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  if (lower.size() != n_ || upper.size() != n_ || (lower.array() > upper.array()).any())
    throw std::invalid_argument(fmt::format("robot link: expected {} ordered joint limits", n_));
  lower_ = lower;
  upper_ = upper;
}

void RobotServerLink::publish(const RobotMeasurement& m, MeasurementHeader& h) {
  h.sequence = ++sequence_;
  h.timestamp_ns = monotonicNanoseconds();
  encodeMeasurement(m, h, out_);
  impl_->pub.send(zmq::const_buffer(out_.data(), out_.size()), zmq::send_flags::dontwait);
}

bool RobotServerLink::receiveOne(int timeout_ms) {
  if (impl_->auth) {  // the handler thread's counters (atomics: no lock in the loop)
    stats_.refused_handshakes = impl_->auth->handshakesRefused();
    stats_.refused_keys = impl_->auth->refusedKeys();
  }
  zmq::pollitem_t item{static_cast<void*>(impl_->sub), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms)) <= 0) return false;
  const auto r = impl_->sub.recv(zmq::mutable_buffer(in_.data(), in_.size()), zmq::recv_flags::dontwait);
  if (!r) return false;
  // A truncated read (larger than the buffer) reports the true size: it fails the size check.
  return accept(in_.data(), r->size);
}

long RobotServerLink::refusedHandshakes() const { return impl_->auth ? impl_->auth->handshakesRefused() : 0; }

bool RobotServerLink::accept(const std::uint8_t* data, std::size_t size) {
  ++stats_.received;
  const ProtocolError e = decodeReferences(data, size, n_, scratch_, scratch_h_);
  if (e != ProtocolError::None) {
    ++stats_.refused[static_cast<std::size_t>(e)];  // a controller of another version counts as "version"
    return false;
  }
  // References answer a measurement this robot published: one beyond the last published is forged or
  // from another robot's run, and taking it would make every genuine reference look older (dropped).
  ProtocolError refused = ProtocolError::None;
  if (scratch_h_.measurement_sequence > sequence_) refused = ProtocolError::Future;
  else if (scratch_h_.measurement_sequence < last_.measurement_sequence) refused = ProtocolError::Stale;
  else if ((scratch_.array() < lower_.array() - kReferenceLimitSlack_rad).any() ||
           (scratch_.array() > upper_.array() + kReferenceLimitSlack_rad).any())
    refused = ProtocolError::JointLimits;  // 1e6 rad is no reference: hold the last good ones
  if (refused != ProtocolError::None) {
    ++stats_.refused[static_cast<std::size_t>(refused)];
    return false;
  }
  if ((scratch_.array() < lower_.array()).any() || (scratch_.array() > upper_.array()).any()) {
    ++stats_.clamped;
    scratch_ = scratch_.cwiseMax(lower_).cwiseMin(upper_);  // in place: no allocation
  }
  ++stats_.accepted;
  q_ref_ = scratch_;
  last_ = scratch_h_;
  last_arrival_ns_ = monotonicNanoseconds();
  return true;
}

bool RobotServerLink::waitForReferences(std::uint64_t sequence, double timeout_s) {
  const std::int64_t deadline = monotonicNanoseconds() + static_cast<std::int64_t>(timeout_s * 1e9);
  for (;;) {
    const std::int64_t left_ns = deadline - monotonicNanoseconds();
    const bool got = receiveOne(left_ns > 0 ? static_cast<int>((left_ns + 999'999) / 1'000'000) : 0);
    if (got && last_.measurement_sequence >= sequence) return true;
    if (monotonicNanoseconds() >= deadline) return false;
  }
}


// --- controller side -------------------------------------------------------------------------------
struct RemoteRobot::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t sub{ctx, zmq::socket_type::sub};
  zmq::socket_t pub{ctx, zmq::socket_type::pub};
};

RemoteRobot::RemoteRobot(const RemoteRobotOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options), latency_(options.latency_capacity) {
  if (options.n_joints <= 0 || options.n_joints > kMaxProtocolJoints)
    throw std::invalid_argument(fmt::format("remote robot: joint count {} outside [1, {}]", options.n_joints, kMaxProtocolJoints));
  if (!(options.loss_timeout_s > 0) || !(options.connect_timeout_s > 0) || !(options.period_s > 0))
    throw std::invalid_argument("remote robot: period and timeouts must be positive");
  const std::string ref_address = referenceAddress(options.address);
  configureSubscriber(impl_->sub);
  configurePublisher(impl_->pub);
  if (!options.server_public_key.empty()) {
    if (const std::string why = CurveKeys::keyProblem(options.server_public_key); !why.empty())
      throw std::invalid_argument("remote robot: the robot's public key: " + why);
    const CurveKeys mine = options.client_keys ? *options.client_keys : CurveKeys::generate();
    makeCurveClient(impl_->sub, options.server_public_key, mine);
    makeCurveClient(impl_->pub, options.server_public_key, mine);
  }
  impl_->sub.connect(options.address);
  impl_->pub.connect(ref_address);
  in_.resize(kMeasurementSize(options.n_joints) + 64);
  out_.resize(kReferenceSize(options.n_joints));
  scratch_m_.joint_positions.resize(options.n_joints);
  scratch_m_.joint_velocities.resize(options.n_joints);
}

RemoteRobot::~RemoteRobot() = default;

std::string RemoteRobot::describe() const {
  return fmt::format("remote robot at {} (protocol v{}, {} joints, {})", options_.address, kRobotProtocolVersion,
                     options_.n_joints, options_.server_public_key.empty() ? "plain TCP" : "CURVE");
}

bool RemoteRobot::read(RobotMeasurement& m) {
  const double timeout = connected() ? options_.loss_timeout_s : options_.connect_timeout_s;
  const std::int64_t deadline = monotonicNanoseconds() + static_cast<std::int64_t>(timeout * 1e9);
  for (;;) {
    const std::int64_t left_ns = deadline - monotonicNanoseconds();
    if (left_ns <= 0) break;
    zmq::pollitem_t item{static_cast<void*>(impl_->sub), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, std::chrono::milliseconds((left_ns + 999'999) / 1'000'000)) <= 0) continue;
    const auto r = impl_->sub.recv(zmq::mutable_buffer(in_.data(), in_.size()), zmq::recv_flags::dontwait);
    if (!r) continue;
    ++stats_.received;
    std::uint16_t version = 0;
    const ProtocolError e = decodeMeasurement(in_.data(), r->size, options_.n_joints, scratch_m_, scratch_header_, &version);
    if (e == ProtocolError::Version)
      throw ProtocolVersionError(fmt::format("the robot at {} speaks robot protocol version {}; this controller speaks {}",
                                             options_.address, version, kRobotProtocolVersion));
    if (e != ProtocolError::None) {
      ++stats_.refused[static_cast<std::size_t>(e)];
      continue;
    }
    if (scratch_header_.sequence <= last_sequence_) {
      // A restarted robot counts from 1 again: after a loss, take it as a new robot.
      if (!lost_) {
        ++stats_.refused[static_cast<std::size_t>(ProtocolError::Stale)];
        continue;
      }
    } else if (last_sequence_ > 0 && !lost_) {
      missed_ += static_cast<long>(scratch_header_.sequence - last_sequence_ - 1);
    }
    ++stats_.accepted;
    m.time_s = scratch_m_.time_s;
    m.joint_positions = scratch_m_.joint_positions;
    m.joint_velocities = scratch_m_.joint_velocities;
    m.left_foot_wrench = scratch_m_.left_foot_wrench;
    m.right_foot_wrench = scratch_m_.right_foot_wrench;
    m.imu = scratch_m_.imu;
    m.has_ground_truth = scratch_m_.has_ground_truth;
    m.true_X_WB = scratch_m_.true_X_WB;
    last_header_ = scratch_header_;
    last_sequence_ = scratch_header_.sequence;
    last_arrival_ns_ = monotonicNanoseconds();
    lost_ = false;
    return true;
  }
  if (!lost_) ++losses_;
  lost_ = true;
  return false;
}

bool RemoteRobot::writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != options_.n_joints || !q_ref.allFinite() || last_sequence_ == 0) return false;
  ReferenceHeader h;
  h.measurement_sequence = last_sequence_;
  h.measurement_timestamp_ns = last_header_.timestamp_ns;
  h.timestamp_ns = monotonicNanoseconds();
  h.flags = lost_ ? kFlagHold : 0;
  encodeReferences(q_ref, h, out_);
  impl_->pub.send(zmq::const_buffer(out_.data(), out_.size()), zmq::send_flags::dontwait);
  if (!lost_) latency_.add(1e-6 * static_cast<double>(h.timestamp_ns - last_arrival_ns_));
  return true;
}

}  // namespace telewalk::io
