#pragma once
/// @file unicycle_planner.hpp
/// The unicycle footstep planner (paper section 2, trajectory layer). A unicycle placed in the
/// mid-feet frame is driven for `horizon_s` so that a point ahead of its axle tracks the goal:
///   y = p + R(theta) d,   u = (v, w) = B(theta)^-1 (y_d_dot - k (y - y_d)),  |v| <= v_max, |w| <= w_max,
/// with v_max = sqrt(L_max^2 - w_nom^2) / T_min * speed_margin, w_max = dtheta_max / T_min *
/// yaw_rate_margin. Footsteps are then taken along the unicycle path, the feet at +-nominal_width/2
/// from it, one every T in [T_min, T_max] (nominal first), under the step limits; a candidate that
/// breaks a limit at every admissible duration is projected onto the limits. When the path ends the
/// last step brings the feet parallel at the nominal width (that squaring step may be shorter than
/// min_step_length). If the path is too slow for any admissible step (every candidate shorter than
/// min_step_length and turning less than min_angle_variation_deg) but not over, the robot waits in
/// double support in 0.1 s increments, so that double support is then longer than the ratio says.
#include "trajectory/footstep_plan.hpp"

#include <string>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::trajectory {

/// What the operator asks for, in the mid-feet frame at the start of the plan (x forward, y left), or
/// for a goal, in the plan's world frame (goalInWorld).
struct PlannerCommand {
  enum class Type {
    Goal,      ///< drive the unicycle's reference point to `goal_M` (the treadmill application's goal)
    Velocity,  ///< forward speed `v_mps` and yaw rate `w_radps` for `duration_s` (turn in place: v = 0)
    Stop,      ///< no motion: at most one step to bring the feet parallel
  };
  Type type = Type::Stop;
  Eigen::Vector2d goal_M = Eigen::Vector2d::Zero();  ///< m, Goal only
  double v_mps = 0.0;                                ///< m/s, Velocity only (clamped to [0, v_max])
  double w_radps = 0.0;                              ///< rad/s, Velocity only (clamped to +-w_max)
  double duration_s = -1.0;                          ///< s, Velocity only; < 0 means the whole horizon
  /// Goal only: goal_M is in the world frame of the plan, not in the plan start's mid-feet frame. A
  /// script that knows where the robot must end uses it: the start (the merge point) lies ahead of the
  /// feet at the time the goal is sent, so a goal relative to the feet then lands past the target by
  /// what the robot walks until the merge point (the kestrel's full walk ended 0.12 m past it).
  bool goal_in_world = false;

  static PlannerCommand goal(double x, double y) { return {Type::Goal, {x, y}, 0, 0, -1, false}; }
  static PlannerCommand goalInWorld(double x_W, double y_W) { return {Type::Goal, {x_W, y_W}, 0, 0, -1, true}; }
  static PlannerCommand velocity(double v, double w, double duration = -1.0) {
    return {Type::Velocity, Eigen::Vector2d::Zero(), v, w, duration, false};
  }
  static PlannerCommand stop() { return {}; }
};

/// Where a plan starts: both feet on the ground at t_start_s, the next step by `first_swing`.
struct PlannerStart {
  double t_start_s = 0.0;
  PlanarPose left;
  PlanarPose right;
  Foot first_swing = Foot::Left;
  double initial_double_support_s = -1.0;  ///< s before the first lift; < 0: start_double_support_s
  /// If true, `first_swing` is chosen by the planner: the foot on the side the path turns or drifts to.
  bool choose_first_swing = false;
};

/// A robot's gait sizes (model::RobotGait: derived from its geometry or given in its TOML), the
/// planner's defaults for nominal_width, min_width, max_step_length and max_angle_variation_deg; a walk
/// config's [planner] keys override them.
struct RobotGaitSizes {
  double step_width_m = 0, min_step_width_m = 0, max_step_length_m = 0, max_turn_per_step_deg = 0;
  std::string source;  ///< where the robot's values came from
};

class UnicyclePlanner {
 public:
  /// Table [planner]. Every field mirrors a key of the same name.
  struct Options {
    double horizon_s = 5.0;                  ///< s, unicycle integration horizon of one plan
    double integration_step_s = 0.01;        ///< s, unicycle integration step
    double unicycle_gain = 10.0;             ///< 1/s, k of the tracking law
    Eigen::Vector2d reference_point{0.1, 0.0};  ///< m, d: tracked point ahead of the axle
    double min_step_length = 0.02;           ///< m, smaller displacements are not worth a step
    double max_step_length = 0.20;           ///< m, max distance from the stance foot to the new foot
    double min_width = 0.15;                 ///< m, min lateral distance in the stance-foot frame
    double nominal_width = 0.16;             ///< m, lateral distance of the feet about the path
    double max_angle_variation_deg = 15.0;   ///< deg, max yaw of the new foot relative to the stance foot
    double min_angle_variation_deg = 2.0;    ///< deg, smaller yaw changes alone are not worth a step
    double min_step_duration_s = 0.75;       ///< s, touchdown-to-touchdown
    double nominal_step_duration_s = 0.80;   ///< s
    double max_step_duration_s = 0.85;       ///< s
    double switch_over_swing_ratio = 0.7;    ///< double-support time / single-support time of a step
    double merge_point_ratio = 0.4;          ///< where in a double support a new plan may start
    double start_double_support_s = 0.6;     ///< s, double support before the first lift from standing
    double final_double_support_s = 0.6;     ///< s, double support after the last touchdown
    double speed_margin = 0.9;               ///< v_max factor
    double yaw_rate_margin = 0.7;            ///< w_max factor
    double stop_tolerance = 0.005;           ///< m, the path is over once the tracked point is this close

    /// Reads [planner]; rejects unknown keys, out-of-range values and inconsistent limits.
    /// [planner]; the four gait keys default to `robot`'s sizes when given (else the built-in values).
    static Options fromConfig(const io::ConfigTable& table, const RobotGaitSizes* robot = nullptr);
    /// The built-in values with `robot`'s gait sizes (a config without [planner]).
    static Options fromRobot(const RobotGaitSizes& robot);
    /// Empty if consistent, else "key: reason".
    std::string check() const;

    double maxSpeed() const;    ///< m/s, v_max
    double maxYawRate() const;  ///< rad/s, w_max
    double singleSupport(double step_duration) const { return step_duration / (1.0 + switch_over_swing_ratio); }
    double doubleSupport(double step_duration) const { return step_duration - singleSupport(step_duration); }
  };

  /// Reserves every buffer for the horizon: replan() then allocates nothing unless a plan has more
  /// than maxSteps() steps (it cannot, by construction).
  explicit UnicyclePlanner(const Options& options);

  const Options& options() const { return options_; }
  int maxSteps() const { return max_steps_; }

  /// Plans from `start` under `command` into `plan` ([out], its buffers reused).
  void plan(const PlannerStart& start, const PlannerCommand& command, FootstepPlan& plan);

 private:
  struct UnicycleSample {
    double x, y, theta;
  };
  void integrate(const PlanarPose& mid, const PlannerCommand& command);
  PlanarPose unicycleAt(double t_rel) const;
  bool pathOverAfter(double t_rel, const PlanarPose& from) const;
  bool feasible(const PlanarPose& stance, Foot foot, const PlanarPose& candidate) const;
  PlanarPose project(const PlanarPose& stance, Foot foot, const PlanarPose& candidate) const;

  Options options_;
  int max_steps_ = 0;
  std::vector<UnicycleSample> path_;
  double path_end_s_ = 0.0;  ///< relative time after which the unicycle is at rest
};

}  // namespace telewalk::trajectory
