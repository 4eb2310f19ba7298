#include "trajectory/footstep_plan.hpp"

#include <algorithm>

namespace telewalk::trajectory {

PlanarPose FootstepPlan::poseAfter(Foot foot, int k) const {
  for (int i = std::min<int>(k, static_cast<int>(steps.size())) - 1; i >= 0; --i)
    if (steps[i].foot == foot) return steps[i].pose;
  return foot == Foot::Left ? left_start : right_start;
}

int FootstepPlan::lastStepLiftedBy(double t) const {
  auto it = std::upper_bound(steps.begin(), steps.end(), t,
                             [](double v, const Footstep& s) { return v < s.t_lift_s; });
  return static_cast<int>(it - steps.begin()) - 1;
}

ContactState FootstepPlan::contactAt(double t) const {
  ContactState c;
  const int j = lastStepLiftedBy(t);
  const int n = static_cast<int>(steps.size());
  if (j < 0) {
    c.left = left_start;
    c.right = right_start;
    c.phase = (n == 0 && t >= t_end_s) ? 1 : 0;
    return c;
  }
  const Footstep& s = steps[j];
  const bool swinging = t < s.t_touchdown_s;
  // Poses: the foot of step j is at its landing pose once landed, else at its previous pose.
  const int k = swinging ? j : j + 1;
  c.left = poseAfter(Foot::Left, k);
  c.right = poseAfter(Foot::Right, k);
  if (swinging) {
    (s.foot == Foot::Left ? c.left_in_contact : c.right_in_contact) = false;
    c.phase = 2 * j + 1;
  } else {
    c.phase = (j == n - 1 && t >= t_end_s) ? 2 * n + 1 : 2 * (j + 1);
  }
  return c;
}

}  // namespace telewalk::trajectory
