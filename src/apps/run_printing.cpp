#include "apps/run_printing.hpp"

#include "runtime/control_worker.hpp"

#include <fmt/format.h>

namespace telewalk::apps {

using runtime::RobotRunSummary;
using runtime::WalkSummary;

void printSummary(const WalkSummary& s) {
  fmt::print("walk summary ({} solver, {:.2f} s simulated, {} cycles at {:.0f} Hz{})\n", s.solver, s.simulated_s, s.cycles,
             1.0 / s.period_s, s.whole_body_mode == "torque" ? ", torque whole-body layer" : "");
  if (!s.robot.empty()) fmt::print("  robot                {} (CoM height {:.3f} m)\n", s.robot, s.com_height_m);
  if (!s.plant_profile.empty()) {
    if (s.plant_mass_kg > 0)
      fmt::print("  plant profile        {} (simulated mass {:.3f} kg, the controller's model {:.3f} kg)\n", s.plant_profile,
                 s.plant_mass_kg, s.model_mass_kg);
    else
      fmt::print("  plant profile        {}\n", s.plant_profile);
  }
  // The default engine goes unsaid (the summaries of before stay as they were).
  if (!s.engine.empty() && s.engine != "simbody") fmt::print("  engine               {}\n", s.engine);
  if (s.deploy) fmt::print("  deploy bundle        {}\n", runtime::describeBundle(*s.deploy));
  for (const std::string& w : s.warnings) fmt::print("  warning              {}\n", w);
  if (s.fell)
    fmt::print("  fell                 yes, at {:.2f} s ({})\n", s.fall_time_s, s.fall_reason);
  else
    fmt::print("  fell                 no\n");
  fmt::print("  {:<20} {}\n", s.has_goal ? "scenario completed" : "ended standing", s.scenario_completed ? "yes" : "no");
  fmt::print("  distance walked      {:.3f} m (path of the true mid-feet point)\n", s.distance_walked_m);
  if (s.has_goal)
    fmt::print("  final pose error     {:.3f} m, {:.1f} deg (the true robot {:.3f} m from its plan's end)\n",
               s.final_position_error_m, s.final_yaw_error_deg, s.plan_final_error_m);
  fmt::print("  steps                {}\n", s.steps);
  fmt::print("  base estimate        {}: drift {:.4f} m at the end, {:.4f} m max (against ground truth)\n",
             s.base_estimator, s.estimate_drift_final_m, s.estimate_drift_max_m);
  if (s.remote)  // the ground truth is the robot's (another process or a real robot)
    fmt::print("  true foot slip       not measured here (the robot is across the protocol)\n");
  else
    fmt::print("  true foot slip       {:.4f} m path of the loaded feet, {:.4f} m net (ground truth)\n", s.foot_slip_path_m,
               s.foot_slip_net_m);
  fmt::print("  contact switches     {} from the foot sensors, {} in the plan\n", s.sensor_contact_switches,
             s.plan_contact_switches);
  fmt::print("  CoP margin per foot  left {:.4f} m min ({:.1f} % of loaded cycles within 1 cm of an edge), right {:.4f} m "
             "min ({:.1f} %)\n", s.cop_margin_min_m[0], 100 * s.cop_near_edge_share[0], s.cop_margin_min_m[1],
             100 * s.cop_near_edge_share[1]);
  fmt::print("  foot stabilizer      CoP error RMS left {:.4f} m, right {:.4f} m; largest height offset {:.4f} / {:.4f} m, "
             "tilt {:.2f} / {:.2f} deg; {} early, {} late touchdowns\n",
             s.stabilizer_cop_error_rms_m[0], s.stabilizer_cop_error_rms_m[1], s.stabilizer_max_height_offset_m[0],
             s.stabilizer_max_height_offset_m[1], s.stabilizer_max_tilt_deg[0], s.stabilizer_max_tilt_deg[1],
             s.early_touchdowns, s.late_touchdowns);
  fmt::print("  CoM tracking RMS     {:.4f} m\n", s.com_rms_m);
  fmt::print("  feet tracking RMS    {:.4f} m\n", s.feet_rms_m);
  fmt::print("  hand tracking RMS    left {:.4f} m / {:.2f} deg, right {:.4f} m / {:.2f} deg\n", s.hand_position_rms_m[0],
             s.hand_orientation_rms_deg[0], s.hand_position_rms_m[1], s.hand_orientation_rms_deg[1]);
  fmt::print("  QP solve time        p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us; {} failures in {} solves\n",
             s.qp_time_us.p50, s.qp_time_us.p99, s.qp_time_us.max, s.qp_failures, s.qp_solves);
  if (s.whole_body_mode == "torque") {
    fmt::print("  QP inequalities      {} of {} solves ended with inequalities active (friction, normal force, torque or "
               "joint limit), median {}, at most {} at once\n",
               s.qp_with_active_inequalities, s.qp_solves, s.qp_median_active_inequalities, s.qp_max_active_inequalities);
    fmt::print("  torque layer         commanded torques up to {:.2f} of their limits, friction up to {:.2f} of the "
               "controller's pyramid (mu of [contact])\n",
               s.torque_limit_ratio_max, s.friction_ratio_max);
  } else {
    fmt::print("  QP inequalities      {} solves ended with a joint limit active, at most {} at once\n",
               s.qp_with_active_inequalities, s.qp_max_active_inequalities);
  }
  fmt::print("  desired ZMP          {} DCM controller: clipped into the support polygon in {} of {} cycles (max {:.4f} m), "
             "outside it by {:.4f} m max; change per cycle within a support phase RMS {:.4f} m, max {:.4f} m "
             "(at {:.2f} s), {:.4f} m max at switches\n",
             s.dcm_controller, s.zmp.clipped_cycles, s.zmp.cycles, s.zmp.max_clip_m, s.zmp.max_violation_m,
             s.zmp.rms_step_m, s.zmp.max_step_m, s.zmp.t_max_step_s, s.zmp.max_step_switch_m);
  if (s.mpc_solves > 0)
    fmt::print("  DCM MPC QP           p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us; {} failures in {} solves\n",
               s.mpc_qp_time_us.p50, s.mpc_qp_time_us.p99, s.mpc_qp_time_us.max, s.mpc_failures, s.mpc_solves);
  fmt::print("  controller cycle     p50 {:.1f} us, p99 {:.1f} us ({:.1f} % of the {:.0f} ms period at p99)\n",
             s.cycle_time_us.p50, s.cycle_time_us.p99, 100 * s.cycle_time_us.p99 * 1e-6 / s.period_s, s.period_s * 1e3);
  if (s.timing.mode == "measured" || s.timing.mode == "profile")
    fmt::print("  time-true            {} computation times{}: {} deadline misses in {} cycles ({} boundaries on held "
               "references, {} late references dropped, policy {}); computation p50 {:.3f} ms, p99 {:.3f} ms, max "
               "{:.3f} ms; measurement -> references applied p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms\n",
               s.timing.mode, s.timing.cpu_scale != 1.0 ? fmt::format(" x {:g} (cpu_scale)", s.timing.cpu_scale) : "",
               s.timing.deadline_misses, s.timing.cycles, s.timing.missed_boundaries, s.timing.dropped_references,
               s.timing.deadline_policy, s.timing.computation_ms.p50, s.timing.computation_ms.p99,
               s.timing.computation_ms.max, s.timing.delay_ms.p50, s.timing.delay_ms.p99, s.timing.delay_ms.max);
  if (s.timing.paced_to_wall_clock)
    fmt::print("  time-true pacing     simulated time held to the wall clock (worker thread: its solutions' age is "
               "real); {} cycles started more than a period late\n", s.timing.behind_wall_clock);
  else if (s.timing.mode == "ideal")
    fmt::print("  time-true            no ([sim] timing = \"ideal\"): the simulated robot waited for every computation\n");
  if (!s.realtime_settings.empty()) fmt::print("  real-time settings   {}\n", s.realtime_settings);
  if (s.worker_thread)
    fmt::print("  worker thread        {}; thread settings {}\n", runtime::describeWorker(s.worker), s.worker_settings);
  if (s.remote) {
    fmt::print("  robot                {}\n", s.robot_interface);
    fmt::print("  robot link           {} loss(es){}, {} missed robot cycles, {} refused messages; measurement -> "
               "references p50 {:.3f} ms, p99 {:.3f} ms\n",
               s.robot_losses, s.robot_lost ? " (run ended: robot silent)" : "", s.robot_missed_cycles,
               s.protocol_refused, s.robot_latency_ms.p50, s.robot_latency_ms.p99);
    if (s.robot_late_cycles >= 0)
      fmt::print("  late references      {} robot cycles ran on the previous references (late or missing), as the robot "
                 "counted them\n", s.robot_late_cycles);
    else
      fmt::print("  late references      not reported by this robot\n");
  } else {
    fmt::print("  simulation           {:.2f} wall s per simulated s{}\n", s.real_time_factor,
               s.pace > 0 ? fmt::format(" of integration; paced at {:g} simulated s per wall s (--pace)", s.pace) : "");
  }
  if (s.qp_recorded > 0 || s.qp_record_dropped > 0)
    fmt::print("  QP recording         {} QPs written, {} dropped; in-loop copy p50 {:.2f} us, p99 {:.2f} us, max {:.2f} us\n",
               s.qp_recorded, s.qp_record_dropped, s.record_copy_us.p50, s.record_copy_us.p99, s.record_copy_us.max);
}

void printRobotSummary(const RobotRunSummary& s) {
  printSummary(s.walk);
  fmt::print("  link                 received {}, accepted {}, dropped {} (", s.link.received, s.link.accepted,
             s.link.dropped_total());
  bool first = true;
  for (std::size_t i = 0; i < s.link.dropped.size(); ++i) {
    if (s.link.dropped[i] == 0) continue;
    fmt::print("{}{} {}", first ? "" : ", ", s.link.dropped[i], io::toString(static_cast<io::DropReason>(i)));
    first = false;
  }
  fmt::print("), {} operator session(s)\n", s.link.sessions);
  fmt::print("  link security        {}{}\n", s.link_security,
             s.link.refused_handshakes > 0 ? fmt::format("; {} handshake(s) refused from {} unknown operator key(s)",
                                                         s.link.refused_handshakes, s.link.refused_keys)
                                           : std::string());
  fmt::print("  latency              operator sample -> joint reference p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms\n",
             s.latency_ms.p50, s.latency_ms.p99, s.latency_ms.max);
  if (s.following_samples > 0)
    fmt::print("  following            heading error RMS {:.1f} deg, final {:.1f} deg, max {:.1f} deg; speed error RMS "
               "{:.3f} m/s (operator vs true base, {} samples)\n",
               s.heading_error_rms_deg, s.heading_error_final_deg, s.heading_error_max_deg, s.speed_error_rms_mps,
               s.following_samples);
  fmt::print("  safety               {} link timeout stop(s), emergency stop {}, {} rejected yaw jumps\n",
             s.link_timeouts,
             s.emergency_stopped ? (s.emergency_stop_source == "view" ? "yes (the view's button)" : "yes") : "no",
             s.rejected_yaw_jumps);
  if (s.page_reports > 0)
    fmt::print("  operator page        head command -> eye frame drawn p50 {:.1f} ms, p99 {:.1f} ms ({} samples); eye view "
               "{:.1f} frames/s\n",
               s.page_latency_p50_ms, s.page_latency_p99_ms, s.page_latency_samples, s.page_eye_fps);
}

}  // namespace telewalk::apps
