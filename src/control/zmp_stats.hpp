#pragma once
/// @file zmp_stats.hpp
/// Statistics of the desired ZMP over a run (SimplifiedModelController::zmpStats(), the run summary).
namespace telewalk::control {

/// The desired ZMP (the DCM controller's output) over the cycles since construction: where it sat
/// against the support polygon and how much it moved from one cycle to the next (chatter).
struct ZmpStats {
  long cycles = 0;
  long clipped_cycles = 0;       ///< cycles whose ZMP the DCM controller moved into the support polygon
  double max_clip_m = 0;         ///< the largest such move, |zmp_demanded - zmp|
  double max_violation_m = 0;    ///< of the ZMP sent on, to the ZMP-box polygon of the plan's contacts at t
  double max_step_m = 0;         ///< largest |zmp(t) - zmp(t - period)| with the same feet in contact in both
  double t_max_step_s = 0;       ///< when
  double rms_step_m = 0;         ///< RMS of the same change over those cycles (the chatter's size)
  long step_cycles = 0;          ///< those cycles
  double max_step_switch_m = 0;  ///< the same over the cycles where the planned contacts changed
};

}  // namespace telewalk::control
