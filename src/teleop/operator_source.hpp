#pragma once
// Where the operator's signals come from, behind one interface: a scripted operator (a walking speed
// profile, turns, reaching motions and head turns, at the headset's rate, with human-like ramps and
// sway) or a recorded session file.
//
// Recorded session format (CSV, one header line, then one sample per line; SI units, quaternions w x y z,
// poses in the headset frame V):
//   t,speed,yaw,head_x,head_y,head_z,head_qw,head_qx,head_qy,head_qz,
//   left_x,left_y,left_z,left_qw,left_qx,left_qy,left_qz,right_x,right_y,right_z,right_qw,right_qx,right_qy,right_qz,estop
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "teleop/vr_retargeting.hpp"

namespace telewalk::teleop {

struct OperatorSample {
  double t_s = 0;
  double user_speed_mps = 0, user_yaw_rad = 0;  ///< treadmill readout
  VrSample vr;                                   ///< headset and hands (vr.user_yaw_rad = user_yaw_rad)
  bool emergency_stop = false;
};

class OperatorSource {
 public:
  virtual ~OperatorSource() = default;
  /// The next sample; false once the source has ended.
  virtual bool next(OperatorSample& s) = 0;
  virtual double rateHz() const = 0;
};

struct ScriptedOperatorOptions {
  double rate_hz = 60.0;          ///< headset rate
  double stand_s = 2.0;           ///< standing before walking
  double walk_speed_mps = 0.15;   ///< the operator's walking speed on the treadmill
  double walk_s = 8.0;            ///< first walk
  double turn_deg = 90.0;         ///< then a turn in place (left positive)
  double turn_s = 5.0;
  double second_walk_s = 4.0;
  double end_stand_s = 3.0;
  double reach_amplitude_m = 0.05;  ///< hand reaching: sinusoid around the rest pose (operator scale)
  double reach_period_s = 4.0;
  double head_turn_deg = 15.0;      ///< the head looks left and right
  double head_period_s = 6.0;
  unsigned seed = 1;                ///< sway and tremor noise
  double duration() const { return stand_s + walk_s + turn_s + second_walk_s + end_stand_s; }
};

class ScriptedOperator final : public OperatorSource {
 public:
  explicit ScriptedOperator(const ScriptedOperatorOptions& o);
  bool next(OperatorSample& s) override;
  double rateHz() const override { return o_.rate_hz; }

 private:
  ScriptedOperatorOptions o_;
  long k_ = 0;
  unsigned state_;
  double noise();
};

/// Parses one CSV row of the session format (25 numbers). Returns an error message, empty on success.
std::string parseSessionRow(const std::string& line, OperatorSample& out);

/// A live source: a headset or treadmill bridge publishes session-format CSV rows (one per ZeroMQ
/// message) on a PUB socket; this SUB socket connects to it. next() waits up to `timeout_s` for a row
/// and ends the source when none comes; malformed rows are skipped and counted.
class LiveSource final : public OperatorSource {
 public:
  LiveSource(const std::string& address, double rate_hz = 60.0, double timeout_s = 2.0);
  ~LiveSource() override;
  bool next(OperatorSample& s) override;
  double rateHz() const override { return rate_; }
  long malformed() const { return malformed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double rate_, timeout_s_;
  long malformed_ = 0;
};

class RecordedSession final : public OperatorSource {
 public:
  /// Reads the CSV; throws std::runtime_error naming the file and line on a malformed row.
  explicit RecordedSession(const std::filesystem::path& csv);
  bool next(OperatorSample& s) override;
  double rateHz() const override { return rate_; }
  static void write(const std::filesystem::path& csv, const std::vector<OperatorSample>& samples);

 private:
  std::vector<OperatorSample> samples_;
  std::size_t i_ = 0;
  double rate_ = 60;
};

}  // namespace telewalk::teleop
