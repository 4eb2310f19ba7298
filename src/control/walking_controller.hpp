#pragma once
// The robot side of the paper's architecture as one control cycle:
//   measurements -> contact detector (foot forces) and base estimator (IMU + leg kinematics, see
//   estimation/) -> measured CoM, DCM, ZMP
//   -> trajectory layer (footsteps, feet, DCM plan) -> simplified-model control (DCM + ZMP-CoM)
//   -> foot stabilizer (the planned soles corrected from the foot F/T sensors, see foot_stabilizer.hpp)
//   -> whole-body QP on the integrated kinematic state -> joint position references.
// A QP result that is not Solved never reaches the robot: the last safe references are held and the
// failure is counted. step() allocates nothing and does no I/O.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

#include "control/foot_stabilizer.hpp"
#include "control/simplified_model_controller.hpp"
#include "control/whole_body/torque_qp.hpp"
#include "control/whole_body_qp.hpp"
#include "estimation/base_estimator.hpp"
#include "estimation/contact_detector.hpp"
#include "io/robot_interface.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "trajectory/walking_trajectory.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// The whole-body layer: the paper's velocity-level QP (joint position references to the servos), or
/// the torque-level QP (joint torques, with a small joint impedance, to a torque-controlled robot).
enum class WholeBodyMode { Velocity, Torque };
const char* toString(WholeBodyMode mode);

/// Everything the controller is configured with, from one file: the walking-layer tables, [whole_body]
/// (mode = "velocity" | "torque"), [whole_body_qp], [whole_body_torque], [solver] and [walking_controller].
struct WalkingControllerOptions {
  WalkingLayersOptions layers;
  WholeBodyMode whole_body_mode = WholeBodyMode::Velocity;
  WholeBodyQpParams whole_body;
  TorqueQpParams whole_body_torque;
  double contact_force_threshold_n = 20.0;  ///< a foot with less vertical force takes no part in the ZMP
  double frame_yaw_time_constant_s = 0.5;   ///< smoothing of the walking frame's yaw (see OperatorTargets)
  estimation::BaseEstimatorOptions base_estimator;      ///< [walking_controller.base_estimator]
  estimation::ContactDetectorOptions contact_detector;  ///< [walking_controller.contact_detector]
  /// [walking_controller.foot_stabilizer]; its min_force_n defaults to contact_force_threshold_n.
  FootStabilizerOptions foot_stabilizer;

  /// The robot's geometry and derived values (CoM height, soles, ZMP boxes) fill what the walk
  /// config, shared by robots, leaves out; overrides more than 5 % off land in layers.trajectory.warnings.
  static WalkingControllerOptions fromConfig(const io::ConfigTable& root, const model::RobotDescription& robot);
};

/// The trajectory layer's view of a robot description.
trajectory::RobotWalkingGeometry walkingGeometry(const model::RobotDescription& robot);

/// Operator-side inputs, expressed in the robot's walking frame F: origin on the ground under the planned
/// CoM, z up, yaw following the mid-feet yaw through a first-order filter. F moves smoothly while the
/// feet step, so hands held still in F do not jump when a foot lands.
struct OperatorTargets {
  Eigen::Isometry3d X_F_left_hand = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_F_right_hand = Eigen::Isometry3d::Identity();
  /// Feed-forward hand velocities in F (linear; angular), e.g. the derivative of a scripted motion.
  Vector6d V_F_left_hand = Vector6d::Zero(), V_F_right_hand = Vector6d::Zero();
  Eigen::Matrix3d R_neck = Eigen::Matrix3d::Identity();  ///< head rotation relative to the home head
};

/// What one cycle sends to the robot: joint position references (velocity layer) or a torque command
/// (torque layer). Sized once (resize), then overwritten in place.
struct JointCommand {
  bool is_torque = false;
  Eigen::VectorXd position;         ///< q_ref [rad] (velocity layer); the torque command's s_ref otherwise
  io::JointTorqueCommand torque;
  void resize(int n) {
    position.setZero(n);
    torque.resize(n);
  }
  /// writeTorqueCommand or writePositionReferences; false if the robot refused it.
  bool sendTo(io::RobotInterface& robot) const {
    return is_torque ? robot.writeTorqueCommand(torque) : robot.writePositionReferences(position);
  }
};

/// One cycle's signals, for summaries and logs.
struct ControllerTelemetry {
  double t_s = 0;
  Eigen::Vector3d com_measured = Eigen::Vector3d::Zero(), com_desired = Eigen::Vector3d::Zero();
  Eigen::Vector2d dcm_measured = Eigen::Vector2d::Zero(), dcm_desired = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp_measured = Eigen::Vector2d::Zero(), zmp_desired = Eigen::Vector2d::Zero();
  Eigen::Isometry3d feet_measured[2], feet_desired[2], hands_measured[2], hands_desired[2];
  bool feet_contact[2] = {true, true};         ///< the plan's
  bool sensor_contact[2] = {true, true};       ///< the contact detector's, from the foot forces
  long sensor_contact_switches = 0;            ///< touchdowns and lift-offs the detector saw since reset
  long stance_switches = 0;                    ///< stance changes of the base estimator since reset
  Eigen::Isometry3d base_estimated = Eigen::Isometry3d::Identity();  ///< the base estimator's X_WB
  qp::QpStatus qp_status = qp::QpStatus::NotSolved;
  double qp_solve_time_s = 0;
  int qp_iterations = 0;
  int qp_active_inequalities = 0;  ///< inequalities in the QP's final working set (joint limits), when the backend says
  /// Torque layer only (0 otherwise), of the last solve: max |tau_j| / tau_max_j, and the largest
  /// |f_t| / (mu f_n) of a loaded sole corner.
  double torque_limit_ratio = 0, friction_ratio = 0;
  double cycle_time_s = 0;
  bool walking = false;
  bool held_reference = false;  ///< the QP failed or the measurement was rejected: references kept
  /// The foot stabilizer (left, right): desired and measured CoP and force, its corrections.
  FootStabilizerFootState stabilizer[2];
  double stabilizer_alpha = 0.5;  ///< the right foot's desired share of the vertical force
  long early_touchdowns = 0, late_touchdowns = 0;  ///< since reset
};

class WalkingController {
 public:
  WalkingController(const model::RobotDescription& robot, const WalkingControllerOptions& options,
                    std::unique_ptr<qp::QpSolver> solver);

  /// Starts standing at the measured posture, the left sole at the world origin (flat, yaw 0).
  void reset(const io::RobotMeasurement& m);

  /// A new planner command from the operator (not per cycle: replanning allocates within bounds).
  /// On a worker (runOnWorker) it is only queued: the next step() hands it to the worker, and the plan
  /// takes over from a merge point at least `planning_lead_s` ahead.
  void setCommand(const trajectory::PlannerCommand& command, double t_s);

  /// The two-thread arrangement: replanning and the DCM MPC's QP leave step() for a worker thread that
  /// calls serveWorker() whenever `doorbell` changes (step() and setCommand() increment and notify it).
  /// Handovers are wait-free both ways (a request flag, triple buffers): step() never waits for the
  /// worker. Call once, after reset(); the worker must stop before the controller is destroyed.
  void runOnWorker(std::atomic<std::uint32_t>* doorbell, double planning_lead_s);
  /// Worker thread: computes a requested plan and solves the newest MPC sample. True if it did work.
  bool serveWorker();
  WorkerStats workerStats() const;
  void setOperatorTargets(const OperatorTargets& targets) { targets_ = targets; }
  /// The home hand poses in F, the natural zero of the operator's hand commands.
  const OperatorTargets& homeTargets() const { return home_targets_; }

  /// One control cycle: returns true when the command was updated from a solved QP (false: held: the
  /// last safe references, or the last torque command). Works in either mode.
  bool step(const io::RobotMeasurement& m, JointCommand& command);
  /// The velocity layer's cycle as joint position references only (in torque mode: false, q_ref the
  /// last measured posture; use the JointCommand overload there).
  bool step(const io::RobotMeasurement& m, Eigen::Ref<Eigen::VectorXd> q_ref);
  WholeBodyMode mode() const { return options_.whole_body_mode; }

  const ControllerTelemetry& telemetry() const { return telemetry_; }
  const trajectory::WalkingTrajectory& trajectory() const { return trajectory_; }
  /// The velocity layer (null in torque mode) and the torque layer (null in velocity mode).
  const WholeBodyQp* velocityQp() const { return wbqp_.get(); }
  const TorqueWholeBodyQp* torqueQp() const { return tqp_.get(); }
  /// The whole-body QP of the mode in use, and its last result (for recording and benchmarks).
  const qp::QpProblem& wholeBodyProblem() const { return tqp_ ? tqp_->problem() : wbqp_->problem(); }
  const qp::QpResult& wholeBodyResult() const { return tqp_ ? tqp_->result() : wbqp_->result(); }
  /// The DCM MPC when the simplified-model layer uses it, else null.
  const DcmMpc* dcmMpc() const { return smc_.mpc(); }
  const SimplifiedModelController& simplifiedModel() const { return smc_; }
  const estimation::BaseEstimator& baseEstimator() const { return estimator_; }
  const estimation::ContactDetector& contactDetector() const { return contacts_; }
  const FootStabilizer& footStabilizer() const { return stabilizer_; }
  bool isStanding(double t_s) const { return trajectory_.isStanding(t_s); }
  /// Mid-feet frame of the plan at t (planar, z = 0).
  Eigen::Isometry3d midFeetFrame(double t_s) const;
  /// The walking frame F of the last cycle.
  const Eigen::Isometry3d& walkingFrame() const { return X_WF_; }
  /// Cycles whose references were held: QP not solved, or measurement rejected.
  long failures() const { return failures_; }
  long rejectedMeasurements() const { return rejected_measurements_; }

 private:
  const model::RobotDescription& robot_;
  WalkingControllerOptions options_;
  trajectory::WalkingTrajectory trajectory_;
  SimplifiedModelController smc_;
  std::unique_ptr<WholeBodyQp> wbqp_;
  std::unique_ptr<TorqueWholeBodyQp> tqp_;
  bool stepTorque(const io::RobotMeasurement& m, JointCommand& command);
  // The cycle's telemetry from the QP's result and what prepare() stored (wb_, com_, zmp_, measured_).
  void fillTelemetry(const qp::QpResult& r, bool ok);
  // The shared part of a cycle (estimation, plan, simplified model, references); false: measurement rejected.
  bool prepare(const io::RobotMeasurement& m);
  const WholeBodyReference* wb_ = nullptr;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_ = Eigen::Vector2d::Zero();
  std::chrono::steady_clock::time_point cycle_start_;
  double cycle_t_s_ = 0;
  io::JointTorqueCommand last_torque_;  // the torque mode's last safe command
  estimation::ContactDetector contacts_;
  estimation::BaseEstimator estimator_;
  FootStabilizer stabilizer_;
  FootStabilizerInput stabilizer_in_;
  SoleTarget stabilized_[2];
  model::RobotData measured_, ik_;  // the estimate as the controller sees it (see step()), the IK state
  Eigen::VectorXd nu_ctrl_;
  static constexpr double kShiftTimeConstant_s = 0.3;  // the plan alignment of the estimate (see step())
  Eigen::Vector3d shift_p_ = Eigen::Vector3d::Zero();
  double shift_yaw_ = 0;
  int soles_[2] = {-1, -1};
  Eigen::Isometry3d X_WB_ik_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd s_ik_, q_safe_, s_lower_, s_upper_;
  Eigen::MatrixXd J_com_;
  WholeBodyQpReferences ref_;
  OperatorTargets targets_, home_targets_;
  Eigen::Matrix3d R_F_torso_home_ = Eigen::Matrix3d::Identity(), R_F_head_home_ = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d X_WF_ = Eigen::Isometry3d::Identity();
  double frame_yaw_ = 0;
  trajectory::WalkingReference plan_ref_;
  ControllerTelemetry telemetry_;
  long failures_ = 0, rejected_measurements_ = 0;
  double dt_;
  // The worker arrangement: one plan request in flight (kIdle -> kRequested by the loop -> kDone by
  // the worker -> installed or refused by the loop -> kIdle), and the newest command waiting behind it.
  void pollPlanner(double t_s);
  void ringDoorbell();
  enum PlanJob : int { kPlanIdle, kPlanRequested, kPlanDone };
  bool on_worker_ = false;
  double planning_lead_s_ = 0, lead_s_ = 0;  // the configured lead; the one in use (doubled after a late plan)
  static constexpr double kMaxPlanningLead_s = 0.5;
  std::atomic<std::uint32_t>* doorbell_ = nullptr;
  std::atomic<int> plan_job_{kPlanIdle};
  trajectory::PlanRequest plan_request_;
  double plan_compute_s_ = 0;  // written by the worker before kPlanDone
  bool has_queued_command_ = false;
  trajectory::PlannerCommand queued_command_;
  WorkerStats worker_stats_;
};

}  // namespace telewalk::control
