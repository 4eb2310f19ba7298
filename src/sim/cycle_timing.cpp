#include "sim/cycle_timing.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <fstream>
#include <stdexcept>

#include "io/config.hpp"
#include "io/robot_protocol.hpp"

namespace telewalk::sim {

const char* toString(TimingMode mode) {
  switch (mode) {
    case TimingMode::Ideal: return "ideal";
    case TimingMode::Measured: return "measured";
    case TimingMode::Profile: return "profile";
  }
  return "?";
}

const char* toString(DeadlinePolicy policy) { return policy == DeadlinePolicy::Hold ? "hold" : "skip-next"; }

const std::vector<std::string>& CycleTimingOptions::configKeys() {
  static const std::vector<std::string> keys{"timing", "deadline_policy", "timing_profile", "constant_cycle_time_s",
                                             "cpu_scale", "timing_seed"};
  return keys;
}

CycleTimingOptions CycleTimingOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  CycleTimingOptions o;
  const std::string mode = t.getChoice("timing", toString(o.mode), {"ideal", "measured", "profile"});
  o.mode = mode == "ideal" ? TimingMode::Ideal : mode == "profile" ? TimingMode::Profile : TimingMode::Measured;
  o.deadline_policy =
      t.getChoice("deadline_policy", "hold", {"hold", "skip-next"}) == "hold" ? DeadlinePolicy::Hold : DeadlinePolicy::SkipNext;
  // Up to 100 x: an onboard computer slower than this machine; below 1: a faster one.
  o.cpu_scale = t.getDouble("cpu_scale", o.cpu_scale, Range{0.01, 100});
  o.seed = static_cast<std::uint64_t>(t.getInt("timing_seed", 1, Range{0, 1e15}));
  const bool has_file = t.has("timing_profile"), has_constant = t.has("constant_cycle_time_s");
  if (o.mode == TimingMode::Profile) {
    if (has_file == has_constant)
      t.fail("timing", "timing = \"profile\" needs exactly one of timing_profile (a cycle-time profile file) and "
                       "constant_cycle_time_s");
    if (has_file) o.profile = t.getFilePath("timing_profile");
    if (has_constant) o.constant_cycle_time_s = t.getDouble("constant_cycle_time_s", Range{0, 10});
  } else {
    for (const char* k : {"timing_profile", "constant_cycle_time_s", "timing_seed"})
      if (t.has(k)) t.fail(k, fmt::format("only used with timing = \"profile\" (timing is \"{}\")", mode));
    if (o.mode == TimingMode::Ideal && t.has("cpu_scale")) t.fail("cpu_scale", "no computation time is simulated with timing = \"ideal\"");
    if (o.mode == TimingMode::Ideal && t.has("deadline_policy")) t.fail("deadline_policy", "no deadline can be missed with timing = \"ideal\"");
  }
  return o;
}

CycleTimeProfile CycleTimeProfile::load(const std::filesystem::path& path) {
  const io::ConfigFile file = io::ConfigFile::load(path);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys({"cycle_time_profile"});
  const io::ConfigTable t = root.table("cycle_time_profile");
  t.rejectUnknownKeys({"solver", "period_s", "source", "cycle_times_s"});
  CycleTimeProfile p;
  p.solver = t.getString("solver", "");
  p.period_s = t.getDouble("period_s", io::Range{1e-4, 1});
  p.source = t.getString("source", "");
  // A computation time is > 0 and at most 10 s (a stuck controller); the robot's period is not a bound.
  p.cycle_times_s = t.getDoubleArray("cycle_times_s", -1, io::Range{0, 10, true, false});
  if (p.cycle_times_s.empty()) t.fail("cycle_times_s", "a profile needs at least one cycle time");
  return p;
}

void CycleTimeProfile::write(const std::filesystem::path& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write the cycle-time profile '{}'", path.string()));
  out << "# telewalk cycle-time profile: per-cycle computation times, for [sim] timing = \"profile\"\n";
  out << "[cycle_time_profile]\n";
  out << fmt::format("solver = \"{}\"\nperiod_s = {:.17g}\nsource = \"{}\"\n", solver, period_s, source);
  out << "cycle_times_s = [\n";
  for (std::size_t i = 0; i < cycle_times_s.size(); ++i)
    out << fmt::format("{:.9g}{}", cycle_times_s[i], (i + 1) % 8 == 0 || i + 1 == cycle_times_s.size() ? ",\n" : ", ");
  out << "]\n";
  if (!out) throw std::runtime_error(fmt::format("cannot write the cycle-time profile '{}'", path.string()));
}

TimeTrueRobot::TimeTrueRobot(SimulatedRobot& robot, const CycleTimingOptions& options, const CycleTimeProfile* profile,
                             int capacity)
    : robot_(robot),
      options_(options),
      profile_(profile),
      pending_(Eigen::VectorXd::Zero(robot.nJoints())),
      capacity_(static_cast<std::size_t>(std::max(capacity, 0))) {
  pending_torque_.resize(robot.nJoints());
  if (options_.mode == TimingMode::Ideal) throw std::invalid_argument("TimeTrueRobot: timing = \"ideal\" needs no time-true robot");
  if (options_.mode == TimingMode::Profile && options_.profile.empty() == false && profile_ == nullptr)
    throw std::invalid_argument("TimeTrueRobot: profile mode with a file needs the loaded profile");
  if (profile_ && !profile_->cycle_times_s.empty()) {
    // The seed picks the start; the profile then plays in cycle order (its phases stay correlated).
    std::uint64_t x = options_.seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL;
    x ^= x >> 31;
    profile_index_ = static_cast<std::size_t>(x % profile_->cycle_times_s.size());
  }
  computation_s_.reserve(capacity_);
  delay_s_.reserve(capacity_);
  if (options_.mode == TimingMode::Measured) wall_s_.reserve(capacity_);
}

std::string TimeTrueRobot::describe() const {
  return fmt::format("time-true ({}, deadline policy {}, cpu scale {:g}{}) {}", toString(options_.mode),
                     toString(options_.deadline_policy), options_.cpu_scale,
                     options_.pace_to_wall_clock ? ", paced to the wall clock" : "", robot_.describe());
}

bool TimeTrueRobot::read(io::RobotMeasurement& m) {
  if (options_.pace_to_wall_clock) {
    // Simulated time is wall time from the first read on: wait until the cycle's start is due.
    const std::int64_t now = io::monotonicNanoseconds();
    if (pace_origin_ns_ == 0) {
      pace_origin_ns_ = now;
      pace_origin_s_ = robot_.cycleStartTime();
    }
    const std::int64_t due =
        pace_origin_ns_ + static_cast<std::int64_t>(1e9 * (robot_.cycleStartTime() - pace_origin_s_));
    if (now < due) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    else if (now > due + static_cast<std::int64_t>(1e9 * robot_.periodSeconds())) ++counters_.behind_wall_clock;
  }
  const bool ok = robot_.read(m);
  measurement_time_s_ = m.time_s;
  read_ns_ = io::monotonicNanoseconds();
  clock_running_ = true;
  return ok;
}

bool TimeTrueRobot::writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != pending_.size() || !q_ref.allFinite()) return false;
  pending_ = q_ref;
  has_pending_ = true;
  pending_is_torque_ = false;
  written_ns_ = io::monotonicNanoseconds();
  return true;
}

bool TimeTrueRobot::writeTorqueCommand(const io::JointTorqueCommand& command) {
  if (!robot_.supportsTorqueCommands() || !command.isValid(static_cast<int>(pending_.size()))) return false;
  pending_torque_ = command;  // into the preallocated vectors: equal sizes (isValid), no allocation
  has_pending_ = true;
  pending_is_torque_ = true;
  written_ns_ = io::monotonicNanoseconds();
  return true;
}

double TimeTrueRobot::computationSeconds() {
  double c = 0;
  if (options_.mode == TimingMode::Measured) {
    // The control thread's time from the measurement to the references (to now, if none were written).
    const std::int64_t end = has_pending_ ? written_ns_ : io::monotonicNanoseconds();
    const double wall = clock_running_ ? 1e-9 * static_cast<double>(std::max<std::int64_t>(end - read_ns_, 0)) : 0.0;
    if (wall_s_.size() < capacity_) wall_s_.push_back(wall);
    c = wall;
  } else if (profile_) {
    c = profile_->cycle_times_s[profile_index_];
    profile_index_ = (profile_index_ + 1) % profile_->cycle_times_s.size();
  } else {
    c = options_.constant_cycle_time_s;
  }
  return c * options_.cpu_scale;
}

void TimeTrueRobot::waitForNextCycle() {
  const double T = robot_.periodSeconds();
  const double t0 = robot_.cycleStartTime();
  const double c = computationSeconds();
  clock_running_ = false;
  ++counters_.cycles;
  if (computation_s_.size() < capacity_) computation_s_.push_back(c);
  else ++counters_.samples_dropped;
  bool apply = has_pending_;
  has_pending_ = false;
  if (c > T) {
    // Overrun: the boundaries before the computation ends pass on the held references.
    ++counters_.deadline_misses;
    const long passed = static_cast<long>(std::ceil(c / T - 1e-9)) - 1;
    for (long i = 0; i < passed; ++i) {
      robot_.waitForNextCycle();
      ++counters_.missed_boundaries;
      if (robot_.hasFallen()) return;
    }
    if (apply && options_.deadline_policy == DeadlinePolicy::SkipNext) {
      ++counters_.dropped_references;
      apply = false;
    }
  }
  if (apply) {
    // The references reach the servos when the computation ends, inside the current period.
    const double arrival = std::max(t0 + c, robot_.cycleStartTime());
    robot_.integrateWithinPeriod(arrival);  // nothing to integrate when it arrives at the period's start
    // Checked when written (writePositionReferences, writeTorqueCommand above).
    if (pending_is_torque_) robot_.writeTorqueCommand(pending_torque_);
    else robot_.writePositionReferences(pending_);
    if (delay_s_.size() < capacity_) delay_s_.push_back(arrival - measurement_time_s_);
  }
  robot_.waitForNextCycle();
}

}  // namespace telewalk::sim
