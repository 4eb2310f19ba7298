#include "runtime/plant_server.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "io/robot_link.hpp"
#include "model/stance.hpp"
#include "runtime/run_recorder.hpp"
#include "sim/engine.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::runtime {

namespace {

// The link's keys, checked before anything else starts: a robot reachable from the network takes
// references only from authenticated controllers, unless the user says otherwise.
io::RobotLinkSecurity linkSecurity(const PlantServerOptions& options, std::string& description) {
  io::RobotLinkSecurity security;
  if (!options.authorized_keys.empty() && options.key_file.empty())
    throw std::invalid_argument("--authorized-keys needs --key-file (the robot's CURVE key pair)");
  if (!options.key_file.empty()) {
    try {
      security.keys = io::CurveKeys::load(options.key_file);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(std::string("--key-file: ") + e.what());
    }
  }
  if (!options.authorized_keys.empty()) security.authorized = io::AuthorizedKeys::load(options.authorized_keys);
  io::requireAuthenticatedUnlessLoopback(options.address, security.authorized.has_value(), options.insecure,
                                         "command the robot");
  description = io::linkSecurityDescription(options.address, security.keys.has_value(),
                                            security.authorized ? security.authorized->keys.size() : 0, "controller");
  return security;
}

}  // namespace

PlantServerSummary runPlantServer(const PlantServerOptions& options) {
  std::string security_description;
  const io::RobotLinkSecurity security = linkSecurity(options, security_description);
  const io::ConfigFile file = io::ConfigFile::load(options.config);
  SimulatedRobotConfig cfg = SimulatedRobotConfig::load(file.root(), "", options.robot);
  const model::RobotDescription& robot = cfg.robot;
  const int n = robot.model.nJoints();
  const double period = cfg.period_s;

  cfg.overrideEngine(options.engine);
  const std::unique_ptr<sim::SimulatedRobot> simulated = sim::makeSimulatedRobot(robot, cfg.sim, cfg.engine, cfg.plant);
  sim::SimulatedRobot& plant = *simulated;
  model::RobotData data(robot.model);
  plant.reset(model::basePoseFromFrame(robot.model, data, robot.home_posture, robot.frames.left_sole,
                                       Eigen::Isometry3d::Identity()),
              robot.home_posture);
  io::RobotServerLink link(options.address, n, security);
  link.setJointLimits(robot.model.lowerLimits(), robot.model.upperLimits());  // absurd references are refused
  PlantServerSummary s;
  s.robot = robot.name;
  s.address = options.address;
  s.profile = cfg.plant.profile.name;
  s.engine = sim::toString(cfg.engine.engine);
  s.security = security_description;
  io::RobotMeasurement m;
  m.joint_positions.resize(n);
  m.joint_velocities.resize(n);
  io::MeasurementHeader h;
  const std::size_t max_cycles = static_cast<std::size_t>(std::ceil(options.duration_s / period)) + 1;
  io::LatencySamples latency(max_cycles);
  fmt::print(stderr, "telewalk plant: {} on {} serving at {} (references on {}), {:.0f} Hz, {}\n", robot.name, s.engine,
             options.address, io::referenceAddress(options.address), 1.0 / period, s.security);
  if (security.keys)
    fmt::print(stderr, "telewalk plant: public key (give it to the controller: --connect-server-key): {}\n",
               security.keys->public_key);

  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  // Until a controller answers, the robot stands still: measurements go out at the robot's rate, the
  // simulated time does not advance (a real robot in position control holds its posture the same way).
  for (;;) {
    plant.read(m);
    h.flags = io::kFlagGroundTruth;
    link.publish(m, h);
    if (link.waitForReferences(h.sequence, period)) break;
    if (std::chrono::duration<double>(clock::now() - wall0).count() > options.wait_for_controller_s) {
      s.link = link.stats();
      s.wall_s = std::chrono::duration<double>(clock::now() - wall0).count();
      return s;  // nobody came: controller_seen stays false
    }
  }
  s.controller_seen = true;
  plant.writePositionReferences(link.references());
  const auto start = clock::now();
  bool controller_lost = false;
  double fall_seen_wall = -1;
  for (std::size_t k = 0; k < max_cycles; ++k) {
    // The robot's clock: cycle k starts at start + k period, or now if integration ran late.
    const auto due = start + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(period * static_cast<double>(k)));
    if (clock::now() > due + std::chrono::microseconds(500)) ++s.overruns;
    std::this_thread::sleep_until(due);
    plant.read(m);
    h.flags = io::kFlagGroundTruth | (plant.fallState().fallen ? io::kFlagFallen : 0u) |
              (controller_lost ? io::kFlagControllerLost : 0u);
    // The controller's summary reports what this robot counted (protocol v2, offset 44).
    h.late_references = static_cast<std::uint32_t>(std::min<long>(s.missed, 0xFFFFFFFFL));
    link.publish(m, h);
    ++s.cycles;
    if (link.waitForReferences(h.sequence, options.reference_wait_s)) {
      ++s.answered;
      latency.add(1e-6 * static_cast<double>(link.lastReferenceArrivalNs() - link.lastHeader().measurement_timestamp_ns));
    } else if (!controller_lost) {
      ++s.missed;
    }
    // The servos track the newest references; with none new they hold the last ones.
    plant.writePositionReferences(link.references());
    const double silent_s = 1e-9 * static_cast<double>(io::monotonicNanoseconds() - link.lastReferenceArrivalNs());
    if (silent_s > options.loss_timeout_s && !controller_lost) {
      controller_lost = true;
      ++s.controller_losses;
      fmt::print(stderr, "telewalk plant: controller lost (no references for {:.0f} ms); servos hold the last references\n",
                 1e3 * silent_s);
    } else if (silent_s <= options.loss_timeout_s) {
      controller_lost = false;
    }
    if (controller_lost && silent_s > options.idle_exit_s) break;
    plant.waitForNextCycle();
    if (plant.fallState().fallen) {
      if (fall_seen_wall < 0) fall_seen_wall = plant.time();
      // Keep publishing a little so that the controller sees the fall flag, then stop.
      if (plant.time() - fall_seen_wall > 0.5) break;
    }
  }
  s.fell = plant.fallState().fallen;
  s.fall_time_s = plant.fallState().time_s;
  s.fall_reason = plant.fallState().reason;
  s.simulated_s = plant.time();
  s.wall_s = std::chrono::duration<double>(clock::now() - start).count();
  s.latency_ms = percentiles(latency.values());
  s.link = link.stats();
  return s;
}

void writePlantServerJson(const PlantServerSummary& s, io::JsonWriter& w) {
  w.beginObject();
  w.field("telewalk_version", telewalkVersion());
  w.field("robot", s.robot);
  w.field("address", s.address);
  w.field("profile", s.profile);
  w.field("engine", s.engine);
  w.field("security", s.security);
  w.field("controller_seen", s.controller_seen);
  w.field("cycles", s.cycles);
  w.field("answered", s.answered);
  w.field("missed", s.missed);
  w.field("overruns", s.overruns);
  w.field("controller_losses", s.controller_losses);
  w.field("fell", s.fell);
  if (s.fell) {
    w.field("fall_time_s", s.fall_time_s);
    w.field("fall_reason", s.fall_reason);
  }
  w.field("simulated_s", s.simulated_s);
  w.field("wall_s", s.wall_s);
  writePercentilesJson(w, "latency_ms", s.latency_ms);
  w.key("link");
  w.beginObject();
  w.field("received", s.link.received);
  w.field("accepted", s.link.accepted);
  w.field("clamped", s.link.clamped);
  w.key("refused");
  w.beginObject();
  for (std::size_t i = 1; i < s.link.refused.size(); ++i)
    w.field(io::toString(static_cast<io::ProtocolError>(i)), s.link.refused[i]);
  w.endObject();
  w.field("refused_handshakes", s.link.refused_handshakes);
  w.field("refused_keys", s.link.refused_keys);
  w.endObject();
  w.endObject();
}

}  // namespace telewalk::runtime
