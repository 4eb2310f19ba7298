#include "runtime/control_session.hpp"

#include <fmt/format.h>

#include "estimation/base_estimator.hpp"
#include "model/stance.hpp"

namespace telewalk::runtime {

ControlSession::ControlSession(SimulatedRobotConfig& cfg, const RobotConnection& connection, int max_cycles)
    : robot_(cfg.robot), timing_profile_(cfg.timing_profile), timing_(cfg.timing), worker_thread_(cfg.worker_thread),
      worker_options_(cfg.worker) {
  start_summary_.solver = std::string(cfg.solver->name());
  start_summary_.period_s = cfg.period_s;
  start_summary_.robot = robot_.name;
  start_summary_.com_height_m = cfg.controller.layers.trajectory.dcm.com_height;
  start_summary_.warnings = cfg.warnings;
  start_summary_.deploy = cfg.deploy;
  start_summary_.plant_profile = connection.remote() ? std::string("remote robot") : cfg.plant.profile.name;
  if (!connection.remote()) start_summary_.engine = sim::toString(cfg.engine.engine);
  start_summary_.base_estimator = estimation::sourceName(cfg.controller.base_estimator.source);
  const int n = robot_.model.nJoints();
  m_.joint_positions.resize(n);
  m_.joint_velocities.resize(n);
  model::RobotData data(robot_.model);
  X_WB0_ = model::basePoseFromFrame(robot_.model, data, robot_.home_posture, robot_.frames.left_sole,
                                    Eigen::Isometry3d::Identity());
  if (connection.remote()) {
    io::RemoteRobotOptions o;
    o.address = connection.address;
    o.n_joints = n;
    o.period_s = cfg.period_s;
    o.loss_timeout_s = connection.loss_timeout_s;
    o.connect_timeout_s = connection.connect_timeout_s;
    o.server_public_key = connection.server_key;
    if (!connection.key_file.empty()) o.client_keys = io::CurveKeys::load(connection.key_file);
    remote_ = std::make_unique<io::RemoteRobot>(o);
    robot_if_ = remote_.get();
    if (!remote_->read(m_))
      throw std::runtime_error(fmt::format(
          "no robot answered at {} within {:g} s (is `telewalk plant --serve {}` running{}?)", connection.address,
          connection.connect_timeout_s, connection.address,
          connection.server_key.empty() ? ", and without --key-file"
                                        : ", with the key pair of that public key, and is this controller's public key "
                                          "in its --authorized-keys"));
    if (m_.has_ground_truth) X_WB0_ = m_.true_X_WB;
  } else {
    sim::SimbodyPlantOptions sim_options = cfg.sim;
    sim_options.exact_reference_times = timing_.mode != sim::TimingMode::Ideal;
    plant_ = sim::makeSimulatedRobot(robot_, sim_options, cfg.engine, cfg.plant);
    robot_if_ = plant_.get();
    plant_->reset(X_WB0_, robot_.home_posture);
    start_summary_.plant_mass_kg = plant_->plantMass();
    start_summary_.model_mass_kg = robot_.model.totalMass();
    plant_->read(m_);
    // Time-true: the plant no longer waits for the controller (sim/cycle_timing.hpp).
    if (timing_.mode != sim::TimingMode::Ideal) {
      // With a worker thread, simulated time follows the wall clock so that its solutions' age is real.
      timing_.pace_to_wall_clock = worker_thread_;
      time_true_ = std::make_unique<sim::TimeTrueRobot>(*plant_, timing_, timing_profile_.get(), std::max(max_cycles, 0));
      robot_if_ = time_true_.get();
    }
  }
  start_summary_.timing.mode = connection.remote() ? std::string("remote robot") : sim::toString(timing_.mode);
  if (time_true_) {
    start_summary_.timing.paced_to_wall_clock = timing_.pace_to_wall_clock;
    start_summary_.timing.deadline_policy = sim::toString(timing_.deadline_policy);
    start_summary_.timing.cpu_scale = timing_.cpu_scale;
  }
  // A torque-level controller on a robot without joint torque control is refused before it starts.
  if (cfg.controller.whole_body_mode == control::WholeBodyMode::Torque && !robot_if_->supportsTorqueCommands())
    throw std::invalid_argument(fmt::format(
        "[whole_body] mode = \"torque\" needs a robot with joint torque control, and {} takes position references "
        "only", robot_if_->describe()));
  start_summary_.whole_body_mode = control::toString(cfg.controller.whole_body_mode);
  controller_ = std::make_unique<control::WalkingController>(robot_, cfg.controller, std::move(cfg.solver));
  controller_->reset(m_);
}

ControlSession::~ControlSession() = default;

void ControlSession::startThreads(bool realtime, WalkSummary& summary) {
  // The CPUs before the loop's thread is pinned to the first: the worker takes the second.
  const std::vector<int> cpus = currentAffinity();
  // The loop's thread as on the robot: FIFO, pinned, memory locked (each reported).
  realtime_ = std::make_unique<ScopedRealTime>(realtime);
  summary.realtime_settings = realtime_->summary();
  // The robot computer's second core: replanning and the MPC's QP off the loop.
  worker_ = startControlWorker(worker_thread_, worker_options_, realtime, cpus, *controller_);
  summary.worker_thread = worker_ != nullptr;
  if (worker_) summary.worker_settings = worker_->realtimeSummary();
}

void ControlSession::stopWorker(WalkSummary& summary) {
  worker_.reset();  // joined: its counters are final
  summary.worker = controller_->workerStats();
}

Eigen::Isometry3d ControlSession::trueBasePose() const {
  if (plant_) return plant_->trueBasePose();
  return m_.has_ground_truth ? m_.true_X_WB : X_WB0_;
}

bool ControlSession::fallen(double* time_s, std::string* reason) const {
  if (plant_) {
    const auto& f = plant_->fallState();
    if (f.fallen) {
      if (time_s) *time_s = f.time_s;
      if (reason) *reason = f.reason;
    }
    return f.fallen;
  }
  if ((remote_->robotFlags() & io::kFlagFallen) == 0) return false;
  if (time_s) *time_s = m_.time_s;
  if (reason) *reason = "reported by the robot";
  return true;
}

double ControlSession::simulatedSeconds() const { return plant_ ? plant_->time() : m_.time_s; }

double ControlSession::realTimeFactor() const {
  return plant_ && plant_->time() > 0 ? plant_->integrationWallSeconds() / plant_->time() : 0;
}

bool RobotLossGuard::lost() {
  const std::int64_t now = io::monotonicNanoseconds();
  if (since_ns_ == 0) since_ns_ = now;
  if (1e-9 * static_cast<double>(now - since_ns_) < give_up_s_) return false;
  summary_.robot_lost = true;
  return true;
}

void reportTiming(ControlSession& session, WalkSummary& s, const std::filesystem::path& profile_path) {
  const sim::TimeTrueRobot* tt = session.timeTrue();
  // runWalk refuses this before the run; here it guards an embedder's call.
  if (!profile_path.empty() && (!tt || tt->options().mode != sim::TimingMode::Measured))
    throw std::runtime_error("--write-timing-profile needs a measured run on the in-process robot ([sim] timing = \"measured\")");
  if (!tt) return;
  const sim::CycleTimingCounters& c = tt->counters();
  s.timing.cycles = c.cycles;
  s.timing.deadline_misses = c.deadline_misses;
  s.timing.missed_boundaries = c.missed_boundaries;
  s.timing.dropped_references = c.dropped_references;
  s.timing.behind_wall_clock = c.behind_wall_clock;
  const auto percentilesMs = [](std::vector<double> seconds) {
    for (double& x : seconds) x *= 1e3;
    return percentiles(std::move(seconds));
  };
  s.timing.computation_ms = percentilesMs(tt->computationTimes());
  s.timing.delay_ms = percentilesMs(tt->measurementToReferenceDelays());
  if (!profile_path.empty()) {
    sim::CycleTimeProfile p;
    p.solver = s.solver;
    p.period_s = s.period_s;
    p.source = fmt::format("telewalk walk, measured on the control thread, {} cycles", tt->measuredWallTimes().size());
    p.cycle_times_s = tt->measuredWallTimes();
    p.write(profile_path);
  }
}

void reportRobotLink(ControlSession& session, WalkSummary& s) {
  s.robot_interface = session.describeRobot();
  io::RemoteRobot* r = session.remote();
  s.remote = r != nullptr;
  if (!r) return;
  s.robot_losses = r->losses();
  s.robot_missed_cycles = r->missedCycles();
  s.robot_late_cycles = static_cast<long>(r->lastHeader().late_references);
  s.protocol_refused = r->stats().refusedTotal();
  s.robot_latency_ms = percentiles(r->latency().values());
}

}  // namespace telewalk::runtime
