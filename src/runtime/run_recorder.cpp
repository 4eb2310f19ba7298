#include "runtime/run_recorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "control/solver_config.hpp"
#include "io/config.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::runtime {

namespace {
Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
}
// Inertia [kg m^2] that each joint's servo drives: its subtree (every body it moves) about the joint
// axis, in the home posture.
std::vector<double> subtreeAxisInertias(const model::RobotDescription& robot) {
  const model::RobotModel& model = robot.model;
  model::RobotData data(model);
  model::forwardKinematics(model, data, Eigen::Isometry3d::Identity(), robot.home_posture);
  std::vector<double> inertia(static_cast<std::size_t>(model.nJoints()), 0.0);
  for (int b = 1; b < model.nBodies(); ++b) {
    const model::Body& body = model.body(b);
    const Eigen::Vector3d c = data.p_WB[b] + data.R_WB[b] * body.com_B;
    const Eigen::Matrix3d I_c = data.R_WB[b] * body.inertia_com_B * data.R_WB[b].transpose();
    for (int a = b; a > 0; a = model.body(a).parent) {  // every joint between the base and b moves b
      const Eigen::Vector3d& axis = data.axis_W[a];
      const Eigen::Vector3d r = c - data.p_WB[a];
      inertia[static_cast<std::size_t>(model.body(a).joint)] +=
          axis.dot(I_c * axis) + body.mass * (r.squaredNorm() - std::pow(axis.dot(r), 2));
    }
  }
  return inertia;
}

// A PD servo of stiffness kp on inertia I oscillates at sqrt(kp / I); an explicit integrator step h is
// stable only for h < 2 sqrt(I / kp), i.e. kp < 4 I / h^2. The integrators here are error-controlled:
// above that bound they shrink their step without end (servo_kp = 1e300 never finished). So each
// controlled joint's servo stiffness (its [joint_groups.*] servo_kp in the robot TOML, else
// [sim] servo_default_stiffness * m g h_com, as the plant resolves them) must stay below 4 I / h^2, with
// I what the joint drives about its axis (its subtree in the home posture, plus the motor's reflected
// inertia when the plant simulates it) and h = max_step_s (fixed_step_s when set).
void checkServoStiffness(const io::ConfigTable* sim, const model::RobotDescription& robot,
                         const sim::SimbodyPlantOptions& options, bool reflected_inertia) {
  // A group's gain is reported at its line of the robot TOML (read again: only on this error path).
  auto failAtGroup = [&](const std::string& group, const char* key, const std::string& why) {
    const io::ConfigFile file = io::ConfigFile::load(robot.toml_path);
    file.root().table("joint_groups").table(group).fail(key, why);
  };
  std::vector<double> inertia = subtreeAxisInertias(robot);
  const double h = options.fixed_step_s > 0 ? options.fixed_step_s : options.max_step_s;
  if (reflected_inertia)
    for (int j = 0; j < robot.model.nJoints(); ++j) {
      const int g = robot.joint_group.empty() ? -1 : robot.joint_group[static_cast<std::size_t>(j)];
      if (g >= 0) inertia[static_cast<std::size_t>(j)] += robot.groups[static_cast<std::size_t>(g)].reflected_inertia_kgm2;
    }
  const double kp_default =
      options.servo_default_stiffness * robot.derived.mass_kg * options.gravity_mps2 * robot.derived.com_height_m;
  for (int j = 0; j < robot.model.nJoints(); ++j) {
    const double I = inertia[static_cast<std::size_t>(j)];
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[static_cast<std::size_t>(j)];
    const bool from_group = g >= 0 && robot.groups[static_cast<std::size_t>(g)].servo_kp > 0;
    const double kp = from_group ? robot.groups[static_cast<std::size_t>(g)].servo_kp : kp_default;
    const double kp_max = 4.0 * I / (h * h);
    // Damping: the servo's fastest mode is (kd + sqrt(kd^2 - 4 kp I)) / 2I when overdamped (-> kd / I);
    // an explicit step h_d follows it stably when |lambda| h_d <= 2, i.e. kd <= 2 I / h_d + kp h_d / 2.
    // The error-controlled integrator shrinks its step below max_step_s for such a mode (the ergoCub's
    // ankles, about 2x), so the bound allows steps down to h_d = max_step_s / 10: at most ten times the
    // steps, a run bounded in time (servo_kd = 1e5 asked for 17000 times and never finished).
    constexpr double kMaxStepShrink = 10.0;
    const double h_d = h / kMaxStepShrink;
    const double kd = from_group ? robot.groups[static_cast<std::size_t>(g)].servo_kd
                                 : options.servo_default_damping_s * kp_default;
    const double kd_max = 2.0 * I / h_d + 0.5 * kp * h_d;
    const std::string name = robot.model.joint(j).name;
    if (I > 0 && kp <= kp_max && !(kd > kd_max)) continue;
    if (I > 0 && kp <= kp_max) {
      const std::string why = fmt::format(
          "servo damping {:g} N m s/rad of joint '{}': expected a value in [0, {:.4g}] N m s/rad = 2 I / h + kp h / 2 "
          "with h = max_step_s / 10 (I = {:.3g} kg m^2 about its axis, kp = {:g} N m/rad; max_step_s = {:g} s), "
          "above which the integrator's steps shrink without bound",
          kd, name, kd_max, I, kp, h);
      if (from_group) failAtGroup(robot.groups[static_cast<std::size_t>(g)].name, "servo_kd", why);
      if (sim != nullptr)
        sim->fail(sim->has("servo_default_damping_s") ? "servo_default_damping_s" : "servo_default_stiffness", why);
      throw io::ConfigError("", 0, 0, "sim.servo_default_damping_s", why);
    }
    const std::string why =
        !(I > 0) ? fmt::format("controlled joint '{}' moves no inertia about its axis: a servo cannot drive it (give "
                               "its links an <inertial>)", name)
                 : fmt::format("servo stiffness {:g} N m/rad of joint '{}': expected a value in (0, {:.4g}] N m/rad = "
                               "4 I / max_step_s^2 (I = {:.3g} kg m^2 about its axis; max_step_s = {:g} s), above "
                               "which the integrator step is unstable", kp, name, kp_max, I, h);
    if (from_group) failAtGroup(robot.groups[static_cast<std::size_t>(g)].name, "servo_kp", why);
    if (sim != nullptr) sim->fail("servo_default_stiffness", why);
    throw io::ConfigError("", 0, 0, "sim.servo_default_stiffness", why);
  }
}

// The servo stability bound's step: the Simbody integrator's largest, or MuJoCo's fixed physics step.
sim::SimbodyPlantOptions stepOfEngine(sim::SimbodyPlantOptions options, const sim::EngineOptions& engine) {
  if (engine.engine == sim::Engine::Mujoco) options.fixed_step_s = engine.mujoco.timestep_s;
  return options;
}

}  // namespace

SimulatedRobotConfig SimulatedRobotConfig::load(const io::ConfigTable& root, const std::string& solver_override,
                                                const std::filesystem::path& robot_override) {
  const io::ConfigTable robot_t = root.table("robot");
  robot_t.rejectUnknownKeys({"description"});
  // A deploy bundle: refused if incompatible, edited or not run as checked, warned if checked elsewhere.
  // Before the robot loads: an edited URDF is reported as edited, not as whatever it now fails.
  std::vector<std::string> deploy_warnings;
  const std::optional<DeployInfo> deployed = readDeployInfo(root, &deploy_warnings);
  if (deployed && !robot_override.empty())
    throw io::ConfigError("", 0, 0, "--robot",
                          fmt::format("{}: a deploy bundle walks the robot it was checked with (its robot/ folder); "
                                      "deploy {} with `telewalk deploy --robot {}`", root.fileName(),
                                      robot_override.string(), robot_override.string()));
  model::RobotDescription robot =
      model::RobotDescription::load(robot_override.empty() ? robot_t.getFilePath("description") : robot_override);
  control::WalkingControllerOptions controller = control::WalkingControllerOptions::fromConfig(root, robot);
  SimulatedRobotConfig c{std::move(robot), std::move(controller), {}, {}, {}, nullptr, nullptr, 0.01, false, {}, {}, {}, {}};
  c.warnings = c.robot.warnings;
  for (std::string& w : deploy_warnings) c.warnings.push_back(std::move(w));
  c.deploy = deployed;
  for (const std::string& w : c.controller.layers.trajectory.warnings) c.warnings.push_back(w);
  if (auto t = root.optionalTable("sim")) {
    c.sim = sim::SimbodyPlantOptions::fromConfig(*t);
    c.timing = sim::CycleTimingOptions::fromConfig(*t);
  }
  c.plant = sim::PlantSetup::fromConfig(root);
  c.period_s = c.controller.layers.trajectory.control_period_s;
  if (deployed) requireRunAsChecked(*deployed, root, solver_override, c.period_s);
  if (std::abs(c.sim.period_s - c.period_s) > 1e-12) {
    if (root.has("sim") && root.table("sim").has("period_s"))
      root.table("sim").fail("period_s", fmt::format("must equal walking.control_period_s = {}", c.period_s));
    c.sim.period_s = c.period_s;
    c.sim.max_step_s = std::min(c.sim.max_step_s, c.period_s);
    // A fixed step must divide the period: the largest one not above the configured step.
    if (c.sim.fixed_step_s > 0) c.sim.fixed_step_s = c.period_s / std::ceil(c.period_s / c.sim.fixed_step_s - 1e-9);
  }
  if (c.timing.mode == sim::TimingMode::Profile && !c.timing.profile.empty()) {
    c.timing_profile = std::make_shared<sim::CycleTimeProfile>(sim::CycleTimeProfile::load(c.timing.profile));
    const sim::CycleTimeProfile& p = *c.timing_profile;
    // A profile of another rate or solver emulates another computer: allowed, and said.
    if (std::abs(p.period_s - c.period_s) > 1e-12)
      c.warnings.push_back(fmt::format("timing profile {} was recorded at {:g} Hz, this run is at {:g} Hz",
                                       c.timing.profile.string(), 1.0 / p.period_s, 1.0 / c.period_s));
    const std::string solver = solver_override.empty() ? root.table("solver").getString("name", "") : solver_override;
    if (!p.solver.empty() && !solver.empty() && p.solver != solver)
      c.warnings.push_back(fmt::format("timing profile {} was recorded with solver {}, this run uses {}",
                                       c.timing.profile.string(), p.solver, solver));
  }
  const auto sim_t = root.optionalTable("sim");
  // The engine's keys once the period is known (the MuJoCo step must divide it).
  if (sim_t) c.engine = sim::EngineOptions::fromConfig(*sim_t, c.period_s);
  checkServoStiffness(sim_t ? &*sim_t : nullptr, c.robot, stepOfEngine(c.sim, c.engine), c.plant.profile.reflected_inertia);
  c.solver = control::makeSolverFromConfig(root.table("solver"), solver_override);
  if (auto t = root.optionalTable("runtime")) {
    t->rejectUnknownKeys({"worker_thread", "planning_lead_s"});
    c.worker_thread = t->getBool("worker_thread", false);
    // At least two control periods (the controller raises it to that); at most a step's double support.
    c.worker.planning_lead_s = t->getDouble("planning_lead_s", c.worker.planning_lead_s, io::Range::between(0.0, 0.5));
    // Given, it is used as given: the controller would raise a lead below two periods without a word.
    if (t->has("planning_lead_s") && c.worker.planning_lead_s < 2 * c.period_s)
      t->fail("planning_lead_s", fmt::format("expected at least two control periods ({} s at {} s)", 2 * c.period_s,
                                             c.period_s));
  }
  return c;
}

void SimulatedRobotConfig::overrideEngine(const std::string& name) {
  if (name.empty()) return;
  engine.overrideEngine(name);
  checkServoStiffness(nullptr, robot, stepOfEngine(sim, engine), plant.profile.reflected_inertia);
}

void SimulatedRobotConfig::overrideTiming(const std::string& mode) {
  if (mode.empty()) return;
  if (mode == "ideal") timing.mode = sim::TimingMode::Ideal;
  else if (mode == "measured") timing.mode = sim::TimingMode::Measured;
  else if (mode == "profile") {
    if (!timing_profile && !(timing.constant_cycle_time_s > 0))
      throw io::ConfigError("", 0, 0, "--timing",
                            "profile needs [sim] timing_profile or constant_cycle_time_s in the config");
    timing.mode = sim::TimingMode::Profile;
  } else {
    throw io::ConfigError("", 0, 0, "--timing", fmt::format("expected ideal, measured or profile, got '{}'", mode));
  }
}

void SimulatedRobotConfig::overrideWholeBody(const std::string& mode) {
  if (mode.empty()) return;
  if (mode == "velocity") controller.whole_body_mode = control::WholeBodyMode::Velocity;
  else if (mode == "torque") controller.whole_body_mode = control::WholeBodyMode::Torque;
  else throw io::ConfigError("", 0, 0, "--whole-body", fmt::format("expected velocity or torque, got '{}'", mode));
}

void RunRecorder::writeLog(const std::filesystem::path& path, const WalkSummary& s, const std::filesystem::path& config) {
  setMetadata("solver", s.solver);
  setMetadata("config", std::filesystem::absolute(config).string());
  setMetadata("telewalk_version", telewalkVersion());
  setMetadata("plant_profile", s.plant_profile);
  setMetadata("engine", s.engine.empty() ? std::string("remote robot") : s.engine);
  setMetadata("robot_interface", s.robot_interface);
  writeLog(path);
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.p50 = v[v.size() / 2];
  p.p99 = v[static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1))];
  p.max = v.back();
  return p;
}

RunRecorder::RunRecorder(const model::RobotDescription& robot, int max_cycles, bool with_log)
    : robot_(robot), truth_(robot.model), log_(with_log ? max_cycles : 0), with_log_(with_log) {
  qp_times_us_.reserve(max_cycles);
  cycle_times_us_.reserve(max_cycles);
  mpc_times_us_.reserve(max_cycles);
  const int n = robot.model.nJoints();
  L_t = log_.addSignal("t", 1);
  L_com = log_.addSignal("com_measured", 3);
  L_comd = log_.addSignal("com_desired", 3);
  L_dcm = log_.addSignal("dcm_measured", 2);
  L_dcmd = log_.addSignal("dcm_desired", 2);
  L_zmp = log_.addSignal("zmp_measured", 2);
  L_zmpd = log_.addSignal("zmp_desired", 2);
  L_lf = log_.addSignal("left_foot_measured", 3);
  L_lfd = log_.addSignal("left_foot_desired", 3);
  L_rf = log_.addSignal("right_foot_measured", 3);
  L_rfd = log_.addSignal("right_foot_desired", 3);
  L_contact = log_.addSignal("feet_contact", 2);
  L_lh = log_.addSignal("left_hand_measured", 6);
  L_lhd = log_.addSignal("left_hand_desired", 6);
  L_rh = log_.addSignal("right_hand_measured", 6);
  L_rhd = log_.addSignal("right_hand_desired", 6);
  L_q = log_.addSignal("joints_measured", n);
  L_qr = log_.addSignal("joints_reference", n);
  L_qpt = log_.addSignal("qp_solve_time_s", 1);
  L_qpi = log_.addSignal("qp_iterations", 1);
  L_qps = log_.addSignal("qp_status", 1);
  L_cyc = log_.addSignal("cycle_time_s", 1);
  L_base = log_.addSignal("true_base", 6);
  L_base_est = log_.addSignal("base_estimated", 6);
  L_sensor_contact = log_.addSignal("feet_contact_sensed", 2);
  L_lfo = log_.addSignal("left_foot_rpy_measured", 3);
  L_lfod = log_.addSignal("left_foot_rpy_desired", 3);
  L_rfo = log_.addSignal("right_foot_rpy_measured", 3);
  L_rfod = log_.addSignal("right_foot_rpy_desired", 3);
  L_cmd = log_.addSignal("operator_command", 2);
  L_wf = log_.addSignal("walking_frame", 6);
  L_lw = log_.addSignal("left_foot_wrench", 6);
  L_rw = log_.addSignal("right_foot_wrench", 6);
  L_stab = log_.addSignal("foot_stabilizer_offsets", 6);
  L_cop = log_.addSignal("foot_stabilizer_cop", 10);
  // What the numbers mean, in the file itself (docs/log_schema.md has the same and more).
  std::string names;
  for (int j = 0; j < n; ++j) names += (j ? "," : "") + robot.model.joint(j).name;
  log_.setText("meta_joint_names", names);
  log_.setText("meta_robot", robot.name);
  // The robot description that ran, so that `view --replay` and `plot` draw this robot and can tell
  // when they are handed another (docs/log_schema.md).
  std::error_code ec;
  const std::filesystem::path toml_abs = std::filesystem::absolute(robot.toml_path, ec);
  log_.setText("meta_robot_toml", (ec ? robot.toml_path : toml_abs).string());
  log_.setText("meta_robot_toml_sha256", robot.toml_sha256);
  log_.setText("meta_robot_urdf_sha256", robot.urdf_sha256);
  if (std::ifstream in{robot.toml_path, std::ios::binary})
    log_.setText("meta_robot_toml_text", std::string(std::istreambuf_iterator<char>(in), {}));
  log_.setText("meta_units", "SI (m, s, rad, N); angles in rad; world frame W z up");
  log_.setText("meta_euler", "*_rpy and the last three columns of hands and bases: roll, pitch, yaw [rad] with "
                             "R = Rz(yaw) Ry(pitch) Rx(roll), in W");
  log_.setText("meta_qp_status", "0 solved, 1 infeasible, 2 dual-infeasible, 3 iteration-limit, 4 time-limit, "
                                 "5 numerical-failure, 6 invalid-input, 7 not-solved");
  log_.setText("meta_schema", "docs/log_schema.md");
}

Eigen::Vector2d RunRecorder::trueMidFeet(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) {
  // The mid-point of the true soles moves only when a foot does, so the body's sway does not count.
  model::forwardKinematics(robot_.model, truth_, X_WB, s);
  return 0.5 * (model::framePose(robot_.model, truth_, robot_.frames.left_sole).translation() +
                model::framePose(robot_.model, truth_, robot_.frames.right_sole).translation())
                   .head<2>();
}

void RunRecorder::start(const Eigen::Isometry3d& X_WB_true, const Eigen::VectorXd& s) {
  last_mid_ = trueMidFeet(X_WB_true, s);
}

void RunRecorder::sample(const control::ControllerTelemetry& tm, const io::RobotMeasurement& m,
                         const Eigen::VectorXd& q_ref, const Eigen::Isometry3d& X_WB_true, bool track) {
  qp_times_us_.push_back(tm.qp_solve_time_s * 1e6);
  cycle_times_us_.push_back(tm.cycle_time_s * 1e6);
  ++solves_;
  if (tm.held_reference) ++failures_;
  if (tm.qp_active_inequalities > 0) ++with_inequalities_;
  max_inequalities_ = std::max(max_inequalities_, tm.qp_active_inequalities);
  ++inequality_histogram_[static_cast<std::size_t>(std::clamp(tm.qp_active_inequalities, 0, 128))];
  torque_ratio_max_ = std::max(torque_ratio_max_, tm.torque_limit_ratio);
  friction_ratio_max_ = std::max(friction_ratio_max_, tm.friction_ratio);
  if (const control::DcmMpc* mpc = controller_ ? controller_->dcmMpc() : nullptr; mpc && !mpc->onWorker()) {
    if (mpc->output().solver_ok)
      mpc_times_us_.push_back(mpc->output().solve_time_s * 1e6);
    else
      ++mpc_failures_;
  }
  if (track) {
    sq_com_ += (tm.com_measured - tm.com_desired).squaredNorm();
    sq_feet_ += 0.5 * ((tm.feet_measured[0].translation() - tm.feet_desired[0].translation()).squaredNorm() +
                       (tm.feet_measured[1].translation() - tm.feet_desired[1].translation()).squaredNorm());
    for (int h = 0; h < 2; ++h) {
      sq_hand_p_[h] += (tm.hands_measured[h].translation() - tm.hands_desired[h].translation()).squaredNorm();
      sq_hand_r_[h] += std::pow(Eigen::AngleAxisd(tm.hands_measured[h].linear() * tm.hands_desired[h].linear().transpose()).angle(), 2);
    }
    ++n_track_;
  }
  for (int f = 0; f < 2; ++f) {
    if (was_contact_[f] && !tm.feet_contact[f]) ++steps_;
    if (was_contact_[f] != tm.feet_contact[f]) ++plan_switches_;
    was_contact_[f] = tm.feet_contact[f];
  }
  // Both start from the same pose, so the estimate's position error is its drift.
  // m's ground truth is the pose when the (possibly delayed) measurement was taken.
  drift_final_ = (tm.base_estimated.translation() - (m.has_ground_truth ? m.true_X_WB : X_WB_true).translation()).norm();
  drift_max_ = std::max(drift_max_, drift_final_);
  sensor_switches_ = tm.sensor_contact_switches;
  // Measured CoP of each loaded foot against its sole rectangle.
  const io::Wrench* w[2] = {&m.left_foot_wrench, &m.right_foot_wrench};
  const double weight = robot_.model.totalMass() * model::RobotDerived::kGravity;
  for (int f = 0; f < 2; ++f) {
    const double fz = (*w[f])[2];
    if (!std::isfinite(fz) || fz < 0.15 * weight) continue;
    const model::SoleRectangle& r = robot_.contact.sole[f];
    const double x = -(*w[f])[4] / fz, y = (*w[f])[3] / fz;
    const double margin = std::min({x - r.x_min, r.x_max - x, y - r.y_min, r.y_max - y});
    cop_margin_min_[f] = std::min(cop_margin_min_[f], margin);
    ++cop_loaded_[f];
    if (margin < 0.01) ++cop_near_edge_[f];
  }
  for (int f = 0; f < 2; ++f) {
    const control::FootStabilizerFootState& st = tm.stabilizer[f];
    if (st.regulated) {
      sq_cop_err_[f] += (st.cop_measured_S - st.cop_desired_S).squaredNorm();
      ++n_regulated_[f];
    }
    max_height_offset_[f] = std::max(max_height_offset_[f], std::abs(st.height_offset_m));
    max_tilt_[f] = std::max(max_tilt_[f], st.tilt_rad.cwiseAbs().maxCoeff());
  }
  early_touchdowns_ = tm.early_touchdowns;
  late_touchdowns_ = tm.late_touchdowns;
  // The true mid-feet point from the truth of the measurement's time (not the noisy encoders).
  const bool truth = m.has_ground_truth && m.true_joint_positions.size() == m.joint_positions.size();
  const Eigen::Vector2d mid = truth ? trueMidFeet(m.true_X_WB, m.true_joint_positions) : trueMidFeet(X_WB_true, m.joint_positions);
  distance_ += (mid - last_mid_).norm();
  last_mid_ = mid;
  if (!with_log_ || !log_.beginSample()) return;
  log_.set(L_t, tm.t_s);
  log_.set(L_com, tm.com_measured);
  log_.set(L_comd, tm.com_desired);
  log_.set(L_dcm, tm.dcm_measured);
  log_.set(L_dcmd, tm.dcm_desired);
  log_.set(L_zmp, tm.zmp_measured);
  log_.set(L_zmpd, tm.zmp_desired);
  log_.set(L_lf, tm.feet_measured[0].translation());
  log_.set(L_lfd, tm.feet_desired[0].translation());
  log_.set(L_rf, tm.feet_measured[1].translation());
  log_.set(L_rfd, tm.feet_desired[1].translation());
  log_.set(L_contact, Eigen::Vector2d(tm.feet_contact[0], tm.feet_contact[1]));
  const int hand_ids[2][2] = {{L_lh, L_lhd}, {L_rh, L_rhd}};
  for (int h = 0; h < 2; ++h) {
    Eigen::Matrix<double, 6, 1> v;
    v << tm.hands_measured[h].translation(), rpy(tm.hands_measured[h].linear());
    log_.set(hand_ids[h][0], v);
    v << tm.hands_desired[h].translation(), rpy(tm.hands_desired[h].linear());
    log_.set(hand_ids[h][1], v);
  }
  log_.set(L_q, m.joint_positions);
  log_.set(L_qr, q_ref);
  log_.set(L_qpt, tm.qp_solve_time_s);
  log_.set(L_qpi, tm.qp_iterations);
  log_.set(L_qps, static_cast<double>(tm.qp_status));
  log_.set(L_cyc, tm.cycle_time_s);
  Eigen::Matrix<double, 6, 1> b;
  b << X_WB_true.translation(), rpy(X_WB_true.linear());
  log_.set(L_base, b);
  b << tm.base_estimated.translation(), rpy(tm.base_estimated.linear());
  log_.set(L_base_est, b);
  log_.set(L_sensor_contact, Eigen::Vector2d(tm.sensor_contact[0], tm.sensor_contact[1]));
  log_.set(L_lfo, rpy(tm.feet_measured[0].linear()));
  log_.set(L_lfod, rpy(tm.feet_desired[0].linear()));
  log_.set(L_rfo, rpy(tm.feet_measured[1].linear()));
  log_.set(L_rfod, rpy(tm.feet_desired[1].linear()));
  log_.set(L_cmd, command_);
  b << X_WF_.translation(), rpy(X_WF_.linear());
  log_.set(L_wf, b);
  log_.set(L_lw, m.left_foot_wrench);
  log_.set(L_rw, m.right_foot_wrench);
  b << tm.stabilizer[0].height_offset_m, tm.stabilizer[0].tilt_rad, tm.stabilizer[1].height_offset_m,
      tm.stabilizer[1].tilt_rad;
  log_.set(L_stab, b);
  Eigen::Matrix<double, 10, 1> c;
  c << tm.stabilizer[0].cop_desired_S, tm.stabilizer[0].cop_measured_S, tm.stabilizer[1].cop_desired_S,
      tm.stabilizer[1].cop_measured_S, tm.stabilizer[0].fz_desired_n, tm.stabilizer[1].fz_desired_n;
  log_.set(L_cop, c);
}

void RunRecorder::finish(WalkSummary& s) const {
  if (n_track_ > 0) {
    const double n = static_cast<double>(n_track_);
    s.com_rms_m = std::sqrt(sq_com_ / n);
    s.feet_rms_m = std::sqrt(sq_feet_ / n);
    for (int h = 0; h < 2; ++h) {
      s.hand_position_rms_m[h] = std::sqrt(sq_hand_p_[h] / n);
      s.hand_orientation_rms_deg[h] = std::sqrt(sq_hand_r_[h] / n) * 180.0 / M_PI;
    }
  }
  s.steps = steps_;
  s.estimate_drift_final_m = drift_final_;
  s.estimate_drift_max_m = drift_max_;
  s.sensor_contact_switches = sensor_switches_;
  s.plan_contact_switches = plan_switches_;
  for (int f = 0; f < 2; ++f) {
    s.cop_margin_min_m[f] = cop_loaded_[f] > 0 ? cop_margin_min_[f] : 0.0;
    s.cop_near_edge_share[f] = cop_loaded_[f] > 0 ? static_cast<double>(cop_near_edge_[f]) / static_cast<double>(cop_loaded_[f]) : 0.0;
  }
  for (int f = 0; f < 2; ++f) {
    s.stabilizer_cop_error_rms_m[f] = n_regulated_[f] > 0 ? std::sqrt(sq_cop_err_[f] / static_cast<double>(n_regulated_[f])) : 0.0;
    s.stabilizer_max_height_offset_m[f] = max_height_offset_[f];
    s.stabilizer_max_tilt_deg[f] = max_tilt_[f] * 180.0 / M_PI;
  }
  s.early_touchdowns = early_touchdowns_;
  s.late_touchdowns = late_touchdowns_;
  s.distance_walked_m = distance_;
  s.qp_solves = solves_;
  s.qp_failures = failures_;
  s.qp_with_active_inequalities = with_inequalities_;
  s.qp_max_active_inequalities = max_inequalities_;
  // The median solve's active inequalities, from the histogram (the lower median for an even count).
  long seen = 0;
  for (std::size_t k = 0; k < inequality_histogram_.size(); ++k) {
    seen += inequality_histogram_[k];
    if (2 * seen >= solves_) {
      s.qp_median_active_inequalities = static_cast<int>(k);
      break;
    }
  }
  s.torque_limit_ratio_max = torque_ratio_max_;
  s.friction_ratio_max = friction_ratio_max_;
  s.qp_time_us = percentiles(qp_times_us_);
  s.cycle_time_us = percentiles(cycle_times_us_);
  if (controller_) {
    s.dcm_controller = std::string(controller_->simplifiedModel().dcmController().name());
    s.zmp = controller_->simplifiedModel().zmpStats();
  }
  s.mpc_solves = static_cast<long>(mpc_times_us_.size()) + mpc_failures_;
  s.mpc_failures = mpc_failures_;
  if (!mpc_times_us_.empty()) s.mpc_qp_time_us = percentiles(mpc_times_us_);
}

}  // namespace telewalk::runtime
