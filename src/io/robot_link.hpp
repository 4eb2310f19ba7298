#pragma once
// The two ends of the robot protocol (io/robot_protocol.hpp) over ZeroMQ:
// - RobotServerLink, the robot's end (the Simbody plant server, or a real robot's adapter): publishes
//   measurements, takes the newest valid references.
// - RemoteRobot, the controller's end: an io::RobotInterface, so the walking controller runs against a
//   robot in another process exactly as against the in-process plant.
// Neither end blocks longer than its timeout; a lost peer is detected within `loss_timeout_s`
// (default 0.1 s) and reported, never waited for.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/curve_auth.hpp"
#include "io/robot_interface.hpp"
#include "io/robot_protocol.hpp"

namespace telewalk::io {

/// A peer that speaks another protocol version: the connection cannot work, so it is an error.
class ProtocolVersionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Latency samples in a buffer preallocated at construction (the loop only writes; the summary takes
/// percentiles of values() afterwards).
class LatencySamples {
 public:
  explicit LatencySamples(std::size_t capacity) { v_.reserve(capacity); }
  void add(double x) {
    if (v_.size() < v_.capacity()) v_.push_back(x);
  }
  std::size_t size() const { return v_.size(); }
  const std::vector<double>& values() const { return v_; }

 private:
  std::vector<double> v_;
};

/// The robot's end of the link secured: CURVE with the robot's key pair (both sockets encrypted) and,
/// with `authorized`, only controllers whose public key is listed get a connection.
struct RobotLinkSecurity {
  std::optional<CurveKeys> keys;
  std::optional<AuthorizedKeys> authorized;  ///< needs keys
};

class RobotServerLink {
 public:
  /// Binds the measurement publisher on `address` (tcp://host:P) and the reference subscriber on P+1.
  RobotServerLink(const std::string& address, int n_joints, const RobotLinkSecurity& security = {});
  ~RobotServerLink();

  /// The joint limits [rad or m] references are checked against (none set: +-inf). A reference within
  /// kReferenceLimitSlack_rad of its range is clamped into it (stats().clamped); one farther out
  /// refuses the whole message (ProtocolError::JointLimits): the servos keep the last references.
  void setJointLimits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);
  /// Slack over the limits before a reference is refused rather than clamped: a controller's
  /// integrated references may overshoot a limit by rounding, 0.05 rad (3 deg) is no longer rounding.
  static constexpr double kReferenceLimitSlack_rad = 0.05;

  /// Publishes one measurement; `h.sequence` and `h.timestamp_ns` are set here (cycle counter, now).
  void publish(const RobotMeasurement& m, MeasurementHeader& h);
  /// Waits at most `timeout_s` for references answering `sequence` (or newer); drains older ones. True
  /// when such references arrived: they are in references(), their header in lastHeader().
  bool waitForReferences(std::uint64_t sequence, double timeout_s);
  const Eigen::VectorXd& references() const { return q_ref_; }
  const ReferenceHeader& lastHeader() const { return last_; }
  /// Monotonic time [ns] of the last valid references (0: none yet).
  std::int64_t lastReferenceArrivalNs() const { return last_arrival_ns_; }
  const ProtocolStats& stats() const { return stats_; }
  /// Handshakes refused for an unknown controller key so far, read from any thread (stats() copies it
  /// on the serving thread only when a message is awaited).
  long refusedHandshakes() const;
  /// One references message as the socket delivers it (the fuzz target's entry; receiveOne's checks):
  /// decoded, judged against the last published measurement and the limits, taken or counted under
  /// its reason. True if taken.
  bool accept(const std::uint8_t* data, std::size_t size);

 private:
  bool receiveOne(int timeout_ms);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_;
  std::vector<std::uint8_t> out_, in_;
  Eigen::VectorXd q_ref_, scratch_, lower_, upper_;
  ReferenceHeader last_{}, scratch_h_{};
  std::uint64_t sequence_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  ProtocolStats stats_;
};

struct RemoteRobotOptions {
  std::string address = "tcp://127.0.0.1:6000";
  int n_joints = 0;                ///< the robot description's controlled joints
  double period_s = 0.01;          ///< the robot's control period (the controller's too)
  double loss_timeout_s = 0.08;    ///< no new measurement for this long: the robot is lost
  double connect_timeout_s = 10;   ///< the first measurement may take this long
  std::size_t latency_capacity = 1 << 20;
  /// The robot's CURVE public key (Z85): the link is encrypted and the robot authenticated. Empty: plain TCP.
  std::string server_public_key;
  /// This controller's key pair, whose public key the robot lists as authorized; none: a fresh pair
  /// (enough for a robot that encrypts without authorized keys).
  std::optional<CurveKeys> client_keys;
};

class RemoteRobot final : public RobotInterface {
 public:
  explicit RemoteRobot(const RemoteRobotOptions& options);
  ~RemoteRobot() override;

  int nJoints() const override { return options_.n_joints; }
  /// Waits for a measurement newer than the last one: up to connect_timeout_s for the first, then up to
  /// loss_timeout_s. False if none came (lost() then says so). Throws ProtocolVersionError when the
  /// robot speaks another protocol version.
  bool read(RobotMeasurement& m) override;
  /// Sends references answering the last measurement read (refused: NaN/Inf or wrong size).
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) override;
  /// The robot paces the loop: read() waits for its next measurement.
  void waitForNextCycle() override {}
  double periodSeconds() const override { return options_.period_s; }
  std::string describe() const override;

  bool connected() const { return last_sequence_ > 0; }
  /// The last read() found no new measurement within the timeout.
  bool lost() const { return lost_; }
  long losses() const { return losses_; }
  /// Measurement sequences skipped (the robot's cycles this controller did not answer).
  long missedCycles() const { return missed_; }
  /// Flags of the last measurement (kFlagFallen, kFlagControllerLost, ...).
  std::uint32_t robotFlags() const { return last_header_.flags; }
  const MeasurementHeader& lastHeader() const { return last_header_; }
  const ProtocolStats& stats() const { return stats_; }
  /// Measurement arrival -> references sent [ms], this side's clock.
  const LatencySamples& latency() const { return latency_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RemoteRobotOptions options_;
  std::vector<std::uint8_t> in_, out_;
  MeasurementHeader last_header_{}, scratch_header_{};
  RobotMeasurement scratch_m_;
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  bool lost_ = false;
  long losses_ = 0, missed_ = 0;
  ProtocolStats stats_;
  LatencySamples latency_;
};

}  // namespace telewalk::io
