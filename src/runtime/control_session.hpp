#pragma once
// The one place that sets a controller up against a robot: the walking controller from the config,
// and either the in-process Simbody plant or a remote robot across the robot protocol
// (io/robot_link.hpp). Both runners (`walk`, `robot`) and embedders use it; the loop then only sees an
// io::RobotInterface, the controller and this session's ground-truth and fall queries.
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "control/walking_controller.hpp"
#include "io/robot_interface.hpp"
#include "io/robot_link.hpp"
#include "runtime/control_worker.hpp"
#include "runtime/realtime.hpp"
#include "runtime/robot_connection.hpp"
#include "runtime/run_recorder.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/engine.hpp"
#include "sim/simbody_plant.hpp"

namespace telewalk::runtime {

class ControlSession {
 public:
  /// Takes the config's solver; `cfg` (its robot description) must outlive the session. Throws std::runtime_error when a remote robot does not answer within
  /// connect_timeout_s, io::ProtocolVersionError when it speaks another protocol version.
  /// `max_cycles`: the run's length, for the time-true robot's preallocated distributions.
  ControlSession(SimulatedRobotConfig& cfg, const RobotConnection& connection = {}, int max_cycles = 0);
  ~ControlSession();
  ControlSession(const ControlSession&) = delete;
  ControlSession& operator=(const ControlSession&) = delete;

  const model::RobotDescription& robot() const { return robot_; }
  control::WalkingController& controller() { return *controller_; }
  io::RobotInterface& robotInterface() { return *robot_if_; }
  /// The in-process simulated robot (either engine), or nullptr for a remote robot.
  sim::SimulatedRobot* plant() { return plant_.get(); }
  io::RemoteRobot* remote() { return remote_.get(); }
  /// The time-true wrapper of the in-process plant ([sim] timing other than "ideal"), else nullptr.
  sim::TimeTrueRobot* timeTrue() { return time_true_.get(); }
  /// The measurement buffer (preallocated), filled by read().
  io::RobotMeasurement& measurement() { return m_; }
  /// The true base pose at the start (ground truth, or the home posture on the left sole if the robot
  /// has none).
  const Eigen::Isometry3d& startBasePose() const { return X_WB0_; }

  /// Reads the next measurement into measurement(); false when the robot is lost (remote only).
  bool read() { return robot_if_->read(m_); }
  /// The true base pose now: the plant's, the remote robot's ground truth, else the start pose.
  Eigen::Isometry3d trueBasePose() const;
  /// The robot's fall detector (the plant's, or the flag the remote robot sends).
  bool fallen(double* time_s, std::string* reason) const;
  double simulatedSeconds() const;
  /// Wall seconds of integration per simulated second (in-process only, else 0).
  double realTimeFactor() const;
  std::string describeRobot() const { return robot_if_->describe(); }
  /// A summary with what the set-up decided: solver, period, robot, CoM height, warnings.
  WalkSummary startSummary() const { return start_summary_; }

  /// The robot computer's arrangement for the run, from the calling (loop) thread: its real-time
  /// settings when `realtime` (runtime/realtime.hpp), and the worker thread when the config asks for
  /// one ([runtime] worker_thread); what was applied goes into `summary`. The settings are undone
  /// when the session ends.
  void startThreads(bool realtime, WalkSummary& summary);
  /// Joins the worker, if any, and puts its final counters into `summary`.
  void stopWorker(WalkSummary& summary);

 private:
  model::RobotDescription& robot_;
  std::unique_ptr<sim::SimulatedRobot> plant_;
  std::unique_ptr<sim::TimeTrueRobot> time_true_;
  std::shared_ptr<const sim::CycleTimeProfile> timing_profile_;
  sim::CycleTimingOptions timing_;
  std::unique_ptr<io::RemoteRobot> remote_;
  io::RobotInterface* robot_if_ = nullptr;
  std::unique_ptr<control::WalkingController> controller_;
  io::RobotMeasurement m_;
  Eigen::Isometry3d X_WB0_ = Eigen::Isometry3d::Identity();
  WalkSummary start_summary_;
  bool worker_thread_ = false;
  ControlWorkerOptions worker_options_;
  std::unique_ptr<ScopedRealTime> realtime_;  // before worker_: the worker stops first
  std::unique_ptr<ControlWorker> worker_;
};

/// The time-true robot's counters and distributions into `s.timing` (the mode alone in ideal mode);
/// writes the measured cycle times as a profile to `profile_path` when it is not empty.
void reportTiming(ControlSession& session, WalkSummary& s, const std::filesystem::path& profile_path = {});

/// Counts a remote robot's silence in a run: lost() is true once it lasted give_up_s (and marks the
/// summary), back() when measurements return.
class RobotLossGuard {
 public:
  RobotLossGuard(const RobotConnection& c, WalkSummary& s) : give_up_s_(c.give_up_s), summary_(s) {}
  bool lost();
  void back() { since_ns_ = 0; }

 private:
  double give_up_s_;
  WalkSummary& summary_;
  std::int64_t since_ns_ = 0;
};

/// The robot-link fields of the summary (interface, losses, missed cycles, latency).
void reportRobotLink(ControlSession& session, WalkSummary& s);

}  // namespace telewalk::runtime
