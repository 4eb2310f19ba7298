#pragma once
/// @file walking_trajectory.hpp
/// The trajectory layer as one object: footstep plan (UnicyclePlanner), feet trajectories and DCM
/// plan, with replanning at merge points. A new command is planned at once, starting from the next
/// merge point of the current plan (a double support at `merge_point_ratio` of its length, or now
/// when standing), from the current plan's feet, DCM and CoM at that instant; it takes over when the
/// time reaches the merge point, so the references stay continuous (DCM C1, CoM C2; C2 / C3 with
/// quintic double supports). Queries for times after a pending switch already use the new plan,
/// so previews (the MPC horizon) see what will happen.
///
/// Allocation: the constructor reserves every buffer; setCommand() (not per cycle) reuses them and
/// allocates nothing for plans within UnicyclePlanner::maxSteps(); advance() and the queries never
/// allocate.
///
/// Replanning on another thread: setCommand() is prepareRequest() + computePlan() + installPlan().
/// prepareRequest() and installPlan() belong to the control loop's thread (they read and switch the
/// plans in effect); computePlan() may run on another thread at the same time as the loop's queries,
/// because it writes only the planner and a third plan slot that is neither in effect nor pending.
/// A request continues the plan in effect when it was made; installPlan() refuses it (stale) once
/// another plan took effect or its start time has passed, and the caller asks again.
#include "trajectory/dcm_trajectory.hpp"
#include "trajectory/feet_trajectory.hpp"
#include "trajectory/support_polygon.hpp"
#include "trajectory/unicycle_planner.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::trajectory {

/// Everything the layers below need at one instant, in W, SI units.
struct WalkingReference {
  double t_s = 0.0;
  DcmState dcm;               ///< planned DCM, ZMP and CoM (x, y) with their derivatives
  double com_height = 0.0;    ///< m, constant CoM height of the plan
  FootState left;             ///< l_sole pose, velocity, contact
  FootState right;            ///< r_sole pose, velocity, contact
  int phase = 0;              ///< ContactState::phase of the plan in effect
};

/// What the trajectory layer takes from the robot description instead of a walk config: the CoM
/// height at the home posture, the sole rectangles, the ZMP boxes (when the robot declares them) and
/// the nominal ZMP in the left sole frame.
struct RobotWalkingGeometry {
  double com_height_m = 0.0;
  RobotGaitSizes gait;  ///< all 0: the planner's built-in defaults (no robot)
  SoleBox sole;
  bool has_zmp_box = false;
  SoleBox zmp_box;
  Eigen::Vector2d zmp_offset = Eigen::Vector2d::Zero();
};

/// One replanning job: everything computePlan() needs, fixed on the loop's thread by prepareRequest().
struct PlanRequest {
  PlannerCommand command;
  PlannerStart start;                       ///< merge point, feet and first swing of the new plan
  DcmTrajectory::InitialState dcm_start;    ///< the plan in effect's DCM and CoM at the merge point
  std::uint64_t base_revision = 0;          ///< revision of the plan in effect it continues
  int slot = -1;                            ///< the plan slot computePlan() writes
  double t_requested_s = 0.0;
};

class WalkingTrajectory {
 public:
  /// The trajectory tables of a config file: [walking], [planner], [feet], [dcm].
  struct Options {
    /// feet.swing_height may be at most this share of dcm.com_height (see fromConfig).
    static constexpr double kMaxSwingHeightRatio = 0.25;
    double control_period_s = 0.01;  ///< [walking] control_period_s: the sampling period of the loop
    UnicyclePlanner::Options planner;
    FeetTrajectory::Options feet;
    DcmTrajectory::Options dcm;
    /// Load-time notes: config values that override the robot's by more than 5 %.
    std::vector<std::string> warnings;

    /// Reads the four tables from the file's root table (each table optional: defaults). With a
    /// robot, its geometry fills the soles, the ZMP boxes, [dcm] com_height and zmp_offset; a config
    /// value of com_height or zmp_offset overrides the robot's.
    static Options fromConfig(const io::ConfigTable& root, const RobotWalkingGeometry* robot = nullptr);
  };

  explicit WalkingTrajectory(const Options& options);
  WalkingTrajectory(const WalkingTrajectory&) = delete;
  WalkingTrajectory& operator=(const WalkingTrajectory&) = delete;

  const Options& options() const { return options_; }
  double omega() const { return plans_[0].dcm.omega(); }

  /// Standing on `left` / `right` from t_s, DCM and CoM at rest at the mid-feet ZMP point.
  void reset(const PlanarPose& left, const PlanarPose& right, double t_s);

  /// Plans `command` from the next merge point after t_now_s (+ one control period), replacing any
  /// pending plan. Returns the time at which the new plan takes over.
  double setCommand(const PlannerCommand& command, double t_now_s);

  /// Loop thread: the request for `command` from the next merge point at least max(one control period,
  /// lead_s) after t_now_s, continuing the plan in effect at t_now_s. Allocation free.
  PlanRequest prepareRequest(const PlannerCommand& command, double t_now_s, double lead_s = 0.0);
  /// Any one thread: computes the request's plan into its slot. Safe beside the loop's queries, not
  /// beside another computePlan(), reset() or setCommand().
  void computePlan(const PlanRequest& request);
  /// Loop thread: makes the computed plan the pending one (it takes over at request.start.t_start_s).
  /// Returns false, changing nothing, when the request is stale: the plan it continues is no longer in
  /// effect (a pending plan took over, or reset()), or its start time is before t_now_s.
  bool installPlan(const PlanRequest& request, double t_now_s);

  /// Makes a pending plan active once t_s has reached its start. Call once per control cycle.
  void advance(double t_s);

  /// The references at t_s (the pending plan's after its start time).
  void evaluate(double t_s, WalkingReference& out) const;
  DcmState dcmAt(double t_s) const { return planAt(t_s).dcm.evaluate(t_s); }
  ContactState contactAt(double t_s) const { return planAt(t_s).footsteps.contactAt(t_s); }
  /// Support polygon at t_s of the feet in contact, with `box` (options().feet.sole or .zmp_box).
  void supportPolygonAt(double t_s, const SoleBox& box, SupportPolygon& out) const;

  /// The footstep plan in effect at t_s.
  const FootstepPlan& footstepsAt(double t_s) const { return planAt(t_s).footsteps; }
  const DcmTrajectory& dcmTrajectoryAt(double t_s) const { return planAt(t_s).dcm; }
  bool hasPendingPlan() const { return pending_; }
  double pendingStart() const { return switch_time_s_; }
  /// True once the plan in effect has ended (feet parallel, DCM at rest).
  bool isStanding(double t_s) const { return t_s >= planAt(t_s).footsteps.t_end_s; }
  /// Changes whenever a plan is computed (for caches keyed on the plan).
  std::uint64_t revision() const { return revision_; }
  /// Revision of the plan in effect at t_s.
  std::uint64_t revisionAt(double t_s) const { return pending_ && t_s >= switch_time_s_ ? pending_revision_ : active_revision_; }

  const UnicyclePlanner& planner() const { return planner_; }

 private:
  struct Plan {
    explicit Plan(const Options& o) : feet(o.feet), dcm(o.dcm) { feet.setPlan(&footsteps); }
    FootstepPlan footsteps;
    FeetTrajectory feet;
    DcmTrajectory dcm;
  };
  const Plan& planAt(double t_s) const {
    return pending_ && t_s >= switch_time_s_ ? plans_[pending_slot_] : plans_[active_];
  }

  Options options_;
  UnicyclePlanner planner_;
  // In effect, pending, and the one a request computes into (while the other two are read).
  std::array<Plan, 3> plans_;
  int active_ = 0, pending_slot_ = 1;
  bool pending_ = false;
  double switch_time_s_ = 0.0;
  std::uint64_t revision_ = 0, active_revision_ = 0, pending_revision_ = 0;
};

}  // namespace telewalk::trajectory
