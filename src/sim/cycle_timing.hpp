#pragma once
// Time-true simulation: the simulated robot does not wait for the controller.
//
// On a robot, the joint references a cycle computes reach the servos only when the computation ends;
// meanwhile the servos track the previous ones, and a computation that overruns the period misses its
// deadline. An ideal simulation (integrate one period per cycle, whatever the controller spent) hides
// both: a 40 ms solve on a 10 ms period then walks like a 40 us one. TimeTrueRobot wraps a simulated
// robot and applies each cycle's references at the simulated instant cycle start + computation time,
// the computation time being
//   - measured: the wall time the control thread spent between reading the measurement and writing
//     the references (what `bench budget` calls the cycle time), times cpu_scale;
//   - profile:  drawn from a recorded cycle-time profile (or a constant), times cpu_scale: the
//     deterministic mode for tests and CI, and the way to emulate a slower robot computer.
// A computation longer than the period is a deadline miss, handled as a joint control board does:
// the servos keep the last references through the missed boundaries; the late references are then
// applied on arrival (deadline_policy "hold") or discarded as stale ("skip-next"); the next cycle
// starts at the first period boundary after the computation ended.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/simulated_robot.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::sim {

enum class TimingMode { Ideal, Measured, Profile };
enum class DeadlinePolicy { Hold, SkipNext };
const char* toString(TimingMode mode);
const char* toString(DeadlinePolicy policy);

/// The [sim] keys of time-true simulation (see the header comment).
struct CycleTimingOptions {
  TimingMode mode = TimingMode::Measured;
  DeadlinePolicy deadline_policy = DeadlinePolicy::Hold;
  std::filesystem::path profile;     ///< profile mode: a cycle-time profile file (CycleTimeProfile)
  double constant_cycle_time_s = 0;  ///< profile mode without a file: every cycle computes this long [s]
  double cpu_scale = 1.0;            ///< computation times are multiplied by this (2: a CPU twice as slow)
  std::uint64_t seed = 1;            ///< profile mode: picks where in the profile the run starts
  /// Simulated time never runs ahead of the wall clock (the run sleeps). Set by the session when a
  /// worker thread computes beside the loop: its solutions then arrive after their real computation
  /// time in simulated time too, so their age is real (unpaced, the simulation runs several times
  /// faster than real time and a solution would arrive that many times too old). Not a [sim] key.
  bool pace_to_wall_clock = false;

  /// The timing keys of a [sim] table (the table's other keys are the plant's).
  static CycleTimingOptions fromConfig(const io::ConfigTable& sim);
  /// The timing keys, for the [sim] table's list of known keys.
  static const std::vector<std::string>& configKeys();
};

/// Per-cycle computation times recorded from a measured run (`walk --write-timing-profile`) or a
/// benchmark (`bench budget --write-profile`), for profile mode. A TOML file:
///   [cycle_time_profile]
///   solver = "active-set"      # the whole-body QP backend it was recorded with
///   period_s = 0.01            # the control period it was recorded at
///   source = "..."             # what recorded it
///   cycle_times_s = [...]      # one computation time per cycle [s], in cycle order
struct CycleTimeProfile {
  std::string solver;
  double period_s = 0;
  std::string source;
  std::vector<double> cycle_times_s;

  /// Throws io::ConfigError (file, line, key) on a malformed or out-of-range profile.
  static CycleTimeProfile load(const std::filesystem::path& path);
  /// Throws std::runtime_error if the file cannot be written.
  void write(const std::filesystem::path& path) const;
};

/// What the time-true robot counted.
struct CycleTimingCounters {
  long cycles = 0;              ///< controller cycles timed
  long deadline_misses = 0;     ///< cycles whose computation overran the period
  long missed_boundaries = 0;   ///< period boundaries the servos passed on held references (overruns)
  long dropped_references = 0;  ///< late references discarded (deadline_policy "skip-next")
  long samples_dropped = 0;     ///< cycles beyond the preallocated capacity (not in the distributions)
  long behind_wall_clock = 0;   ///< paced: cycles that ended later than their simulated time in wall time
};

class TimeTrueRobot final : public io::RobotInterface {
 public:
  /// `profile` (profile mode with a file) must outlive this object. `capacity`: the most cycles whose
  /// times are kept for the distributions (preallocated here: the loop does not allocate).
  TimeTrueRobot(SimulatedRobot& robot, const CycleTimingOptions& options, const CycleTimeProfile* profile,
                int capacity);

  int nJoints() const override { return robot_.nJoints(); }
  /// Reads the robot's measurement and starts the cycle's computation clock.
  bool read(io::RobotMeasurement& m) override;
  /// Takes the references (checked as the robot would: size, finiteness) and stops the clock; they
  /// reach the servos in waitForNextCycle(), at cycle start + computation time.
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) override;
  /// The robot's answer: a torque command is held like references and applied at the same instant.
  bool supportsTorqueCommands() const override { return robot_.supportsTorqueCommands(); }
  /// Takes the command (checked as the robot would: isValid, torque control) and stops the clock; it
  /// reaches the joints in waitForNextCycle(), at cycle start + computation time, as references do.
  bool writeTorqueCommand(const io::JointTorqueCommand& command) override;
  /// Integrates to the cycle's references' arrival with the old ones, applies them, and integrates
  /// to the next period boundary (across missed ones after an overrun).
  void waitForNextCycle() override;
  double periodSeconds() const override { return robot_.periodSeconds(); }
  std::string describe() const override;

  const CycleTimingOptions& options() const { return options_; }
  const CycleTimingCounters& counters() const { return counters_; }
  /// Per cycle: the computation time as simulated [s] (scaled), and the delay from the measurement's
  /// time to its references' application [s] (cycles whose references were applied).
  const std::vector<double>& computationTimes() const { return computation_s_; }
  const std::vector<double>& measurementToReferenceDelays() const { return delay_s_; }
  /// Measured mode: the wall-clock computation times before scaling (a profile of this machine).
  const std::vector<double>& measuredWallTimes() const { return wall_s_; }

 private:
  double computationSeconds();

  SimulatedRobot& robot_;
  CycleTimingOptions options_;
  const CycleTimeProfile* profile_;
  std::size_t profile_index_ = 0;
  Eigen::VectorXd pending_;
  io::JointTorqueCommand pending_torque_;  // sized once; used when pending_is_torque_
  bool has_pending_ = false;
  bool pending_is_torque_ = false;
  bool clock_running_ = false;
  std::int64_t read_ns_ = 0, written_ns_ = 0;
  std::int64_t pace_origin_ns_ = 0;  // paced: wall time of simulated time pace_origin_s_
  double pace_origin_s_ = 0;
  double measurement_time_s_ = 0;
  CycleTimingCounters counters_;
  std::vector<double> computation_s_, delay_s_, wall_s_;
  std::size_t capacity_;
};

}  // namespace telewalk::sim
