// The cost of securing the links (issue 23), on loopback, one process:
// - BM_RobotProtocolRoundTrip/{plain,curve}: one robot cycle across the robot protocol at 1 kHz, the
//   robot publishing a measurement until its references arrive (the controller on another thread:
//   read, answer at once); CURVE with the robot's key pair and one authorized controller key.
//   Per-cycle p50/p99/max, and cycles not answered within 5 ms.
// - BM_OperatorLinkThroughput/{plain,curve}: 1000 operator commands (batches of 50, under the
//   publisher's high-water mark) until the robot took them all; messages per second.
// Run: build/bin/bench_link --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>
#include <stdexcept>

#include "io/operator_link.hpp"
#include "io/robot_link.hpp"
#include "support/sample_stats.hpp"

namespace telewalk::io {
namespace {

constexpr int kJoints = 32;  // the iCub's controlled joints fit; the message is 8 n bytes per vector

RobotMeasurement measurement() {
  RobotMeasurement m;
  m.joint_positions = Eigen::VectorXd::Constant(kJoints, 0.1);
  m.joint_velocities = Eigen::VectorXd::Zero(kJoints);
  return m;
}

// Free port pair chosen by binding port 0 through ZeroMQ itself, then released.
std::string loopbackAddress() {
  for (int attempt = 0; attempt < 50; ++attempt) {
    RobotCommandReceiver probe("tcp://127.0.0.1:*", LinkLimits{});
    const std::string e = probe.endpoint();
    const int port = std::stoi(e.substr(e.rfind(':') + 1));
    if (port < 65000) return "tcp://127.0.0.1:" + std::to_string(port);
  }
  throw std::runtime_error("no port");
}

void BM_RobotProtocolRoundTrip(benchmark::State& state) {
  const bool curve = state.range(0) != 0;
  const std::string address = loopbackAddress();
  const CurveKeys robot_keys = CurveKeys::generate(), controller = CurveKeys::generate();
  RobotLinkSecurity security;
  RemoteRobotOptions o;
  o.address = address;
  o.n_joints = kJoints;
  o.connect_timeout_s = 5;
  o.loss_timeout_s = 0.05;
  if (curve) {
    security.keys = robot_keys;
    security.authorized = AuthorizedKeys{};
    security.authorized->keys.push_back(decodeCurvePublicKey(controller.public_key));
    o.server_public_key = robot_keys.public_key;
    o.client_keys = controller;
  }
  RobotServerLink server(address, kJoints, security);
  // The controller on its own thread, as in its own process: it answers each measurement at once.
  std::atomic<bool> stop{false};
  std::thread controller_thread([&] {
    RemoteRobot robot(o);
    RobotMeasurement in = measurement();
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(kJoints, 0.2);
    while (!stop)
      if (robot.read(in)) robot.writePositionReferences(q);
  });
  RobotMeasurement m = measurement();
  MeasurementHeader h;
  // Connected both ways before timing: PUB/SUB drops what precedes the subscription.
  for (int k = 0; k < 2000; ++k) {
    server.publish(m, h);
    if (server.waitForReferences(h.sequence, 0.01)) break;
  }
  // Per cycle: measurement published -> its references received (the robot's view, as `plant --serve`
  // reports it). A cycle without an answer within 5 ms (the plant's --reference-wait) is counted as missed, not timed.
  std::vector<double> samples;
  long missed = 0;
  // Paced at 1 kHz, a fast robot's rate: back to back, a publisher with a high-water mark of 4
  // outruns the subscriber's credit updates and drops one message in five (libzmq's pipe accounting).
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    const auto t0 = std::chrono::steady_clock::now();
    server.publish(m, h);
    const bool answered = server.waitForReferences(h.sequence, 0.005);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(dt);
    if (answered) samples.push_back(dt);
    else ++missed;
  }
  stop = true;
  controller_thread.join();
  bench::reportPercentiles(state, samples);
  state.counters["missed"] = static_cast<double>(missed);
  state.SetLabel(curve ? "curve + authorized key" : "plain TCP");
}
BENCHMARK(BM_RobotProtocolRoundTrip)->Arg(0)->Arg(1)->Iterations(5000)->UseManualTime();

void BM_OperatorLinkThroughput(benchmark::State& state) {
  const bool curve = state.range(0) != 0;
  const CurveKeys server = CurveKeys::generate(), op_keys = CurveKeys::generate();
  std::optional<CurveKeys> keys;
  std::optional<AuthorizedKeys> authorized;
  if (curve) {
    keys = server;
    authorized = AuthorizedKeys{};
    authorized->keys.push_back(decodeCurvePublicKey(op_keys.public_key));
  }
  LinkLimits limits;
  limits.max_age_s = 10;  // a burst queued behind the previous one is not stale here
  RobotCommandReceiver robot("tcp://127.0.0.1:*", limits, keys, authorized);
  OperatorPublisher op(robot.endpoint(), curve ? server.public_key : "", op_keys);
  OperatorCommand c;
  c.session = op.session();
  // Connected before timing.
  for (int k = 0; k < 100000 && robot.stats().accepted == 0; ++k) {
    c.sequence = op.nextSequence();
    c.timestamp_s = systemClockSeconds();
    op.publish(c);
    robot.poll(systemClockSeconds());
  }
  // Batches of 50 under the publisher's high-water mark (100); a batch is waited for at most 0.2 s
  // (a PUB socket may still drop when the subscriber's credit lags), what did not arrive is counted.
  constexpr int kBatch = 50, kBatches = 20;
  long messages = 0, lost = 0;
  for (auto _ : state) {
    for (int b = 0; b < kBatches; ++b) {
      const long before = robot.stats().accepted;
      const double now = systemClockSeconds();
      for (int k = 0; k < kBatch; ++k) {
        c.sequence = op.nextSequence();
        c.timestamp_s = now;
        op.publish(c);
      }
      const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
      while (robot.stats().accepted - before < kBatch && std::chrono::steady_clock::now() < end)
        robot.poll(systemClockSeconds());
      messages += robot.stats().accepted - before;
      lost += kBatch - (robot.stats().accepted - before);
    }
  }
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["messages_per_s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
  state.SetLabel(curve ? "curve + authorized key" : "plain TCP");
}
BENCHMARK(BM_OperatorLinkThroughput)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace telewalk::io

BENCHMARK_MAIN();
