#pragma once
/// @file footstep_plan.hpp
/// A footstep plan: where each foot lands and when, and the contact phases that follow from it.
///
/// Timeline of a plan with N steps (DS double support, SS single support):
///   DS_0 [t_start, lift_1] SS_1 [lift_1, touchdown_1] DS_1 [touchdown_1, lift_2] ... SS_N DS_N
///   [touchdown_N, t_end]; after t_end the robot stands on both feet. Steps alternate feet.
#include "trajectory/walking_types.hpp"

#include <vector>

namespace telewalk::trajectory {

/// One step: `foot` lifts off at t_lift_s and lands at `pose` at t_touchdown_s.
struct Footstep {
  Foot foot = Foot::Left;
  PlanarPose pose;            ///< sole pose at touchdown, in W
  double t_lift_s = 0.0;      ///< s, start of the swing (end of the preceding double support)
  double t_touchdown_s = 0.0; ///< s, end of the swing
};

/// Which feet are on the ground, and where, at one instant.
struct ContactState {
  bool left_in_contact = true;
  bool right_in_contact = true;
  PlanarPose left;   ///< pose of the left sole when in contact (its last landing pose otherwise)
  PlanarPose right;  ///< pose of the right sole when in contact (its last landing pose otherwise)
  int phase = 0;     ///< index of the phase: 2k is DS_k, 2k-1 is SS_k; 2N+1 is standing after t_end
};

struct FootstepPlan {
  double t_start_s = 0.0;
  double t_end_s = 0.0;          ///< end of the final double support; standing afterwards
  PlanarPose left_start;         ///< feet at t_start_s (both in contact)
  PlanarPose right_start;
  std::vector<Footstep> steps;   ///< in time order, alternating feet

  /// Pose of `foot` after the first `k` steps (k = 0: the start pose).
  PlanarPose poseAfter(Foot foot, int k) const;
  /// Contact state at time t (t < t_start_s is clamped). Allocation free; O(log N).
  ContactState contactAt(double t) const;
  /// Index of the last step with t_lift_s <= t, or -1.
  int lastStepLiftedBy(double t) const;
  int numPhases() const { return 2 * static_cast<int>(steps.size()) + 2; }
};

}  // namespace telewalk::trajectory
