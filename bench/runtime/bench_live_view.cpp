// The live 3D view's cost inside the control cycle: LiveView::publish (building the frame from the
// controller's telemetry and plan, and handing it to the server), with no browser and with a client
// streaming /events at the same time (the server formatting and sending JSON on its own threads).
// The target of issue 17: p99 <= 5 us, and no wait on the server whatever it does.
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>

#include "control/ideal_robot.hpp"
#include "io/config.hpp"
#include "runtime/live_view.hpp"
#include "solvers/registry.hpp"
#include "support/sample_stats.hpp"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers parsed after it.
#include <httplib.h>

namespace {

using namespace telewalk;

void BM_LiveViewPublish(benchmark::State& state, bool with_client) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(TELEWALK_SOURCE_DIR "/config/walk.toml");
  const auto options = control::WalkingControllerOptions::fromConfig(cfg.root(), robot);
  control::WalkingController ctl(robot, options, qp::makeSolver("active-set"));
  control::IdealRobot ideal(robot, options.layers.trajectory.control_period_s);
  ctl.reset(ideal.measurement());
  Eigen::VectorXd q_ref(robot.model.nJoints());
  ctl.setCommand(trajectory::PlannerCommand::goal(0.6, 0.0), 0.0);  // a plan with footsteps to copy
  for (int k = 0; k < 200; ++k) {
    ctl.step(ideal.measurement(), q_ref);
    ideal.apply(q_ref, ctl.telemetry().feet_contact);
  }
  runtime::LiveView view(0, robot, "active-set", /*decimation=*/1);
  std::atomic<bool> stop{false};
  std::atomic<long> bytes{0};
  std::thread client;
  if (with_client) {
    client = std::thread([&] {
      httplib::Client cli("127.0.0.1", view.port());
      cli.set_read_timeout(2, 0);
      cli.Get("/events", [&](const char*, size_t n) {
        bytes += static_cast<long>(n);
        return !stop.load();
      });
    });
    while (bytes.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::vector<double> samples;
  samples.reserve(1 << 16);
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  double t = ideal.measurement().time_s;
  for (auto _ : state) {
    {
      bench::SampleTimer timer(state, samples);
      view.publish(ctl, X_WB, ideal.measurement().joint_positions, t);
    }
    t += 0.01;
    // The loop's pace (100 Hz would make the run long): 1 ms between frames leaves the server busy.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop = true;
  if (client.joinable()) client.join();
  bench::reportPercentiles(state, samples);
  state.counters["client_bytes"] = static_cast<double>(bytes.load());
}
BENCHMARK_CAPTURE(BM_LiveViewPublish, no_client, false)->UseManualTime()->Iterations(3000);
BENCHMARK_CAPTURE(BM_LiveViewPublish, streaming_client, true)->UseManualTime()->Iterations(3000);

}  // namespace

BENCHMARK_MAIN();
