// Replanning split for another thread (issue 16): prepareRequest() + computePlan() + installPlan() is
// setCommand(), a request for a plan that is no longer in effect or whose merge point has passed is
// refused without changing anything, and computePlan() on a second thread leaves the plans the loop
// reads untouched.
#include "trajectory/walking_trajectory.hpp"

#include "io/config.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace telewalk::trajectory {
namespace {

WalkingTrajectory::Options shippedOptions() {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  return WalkingTrajectory::Options::fromConfig(file.root());
}

// The references of both at every period over [t0, t1], bit for bit.
void expectSameReferences(const WalkingTrajectory& a, const WalkingTrajectory& b, double t0, double t1, double dt) {
  WalkingReference ra, rb;
  for (double t = t0; t <= t1; t += dt) {
    a.evaluate(t, ra);
    b.evaluate(t, rb);
    ASSERT_EQ(ra.dcm.dcm, rb.dcm.dcm) << "t = " << t;
    ASSERT_EQ(ra.dcm.com, rb.dcm.com) << "t = " << t;
    ASSERT_EQ(ra.left.pose.x, rb.left.pose.x) << "t = " << t;
    ASSERT_EQ(ra.right.pose.y, rb.right.pose.y) << "t = " << t;
    ASSERT_EQ(ra.phase, rb.phase) << "t = " << t;
  }
}

void walkTo(WalkingTrajectory& w, double t0, double t1, double dt) {
  for (double t = t0; t < t1; t += dt) w.advance(t);
}

TEST(PlanHandover, SplitEqualsSetCommand) {
  const auto o = shippedOptions();
  const double dt = o.control_period_s;
  WalkingTrajectory sync(o), split(o);
  for (WalkingTrajectory* w : {&sync, &split}) w->reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  sync.setCommand(PlannerCommand::goal(1.0, 0.0), 0.0);
  PlanRequest r = split.prepareRequest(PlannerCommand::goal(1.0, 0.0), 0.0);
  split.computePlan(r);
  ASSERT_TRUE(split.installPlan(r, 0.0));
  expectSameReferences(sync, split, 0.0, 2.3, dt);
  // A replan while walking, with a pending plan in place: the new one replaces it in both.
  walkTo(sync, 0.0, 2.3, dt);
  walkTo(split, 0.0, 2.3, dt);
  const double t_sync = sync.setCommand(PlannerCommand::goal(0.6, 0.4), 2.3);
  r = split.prepareRequest(PlannerCommand::goal(0.6, 0.4), 2.3);
  EXPECT_EQ(r.start.t_start_s, t_sync);
  split.computePlan(r);
  ASSERT_TRUE(split.installPlan(r, 2.3));
  expectSameReferences(sync, split, 2.3, 8.0, dt);
}

TEST(PlanHandover, LeadMovesTheMergePointAhead) {
  const auto o = shippedOptions();
  WalkingTrajectory w(o);
  w.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  // Standing: the plan starts one period ahead, or after the lead.
  EXPECT_NEAR(w.prepareRequest(PlannerCommand::goal(1.0, 0.0), 0.0).start.t_start_s, o.control_period_s, 1e-12);
  EXPECT_NEAR(w.prepareRequest(PlannerCommand::goal(1.0, 0.0), 0.0, 0.05).start.t_start_s, 0.05, 1e-12);
}

TEST(PlanHandover, StaleRequestsAreRefusedAndChangeNothing) {
  const auto o = shippedOptions();
  const double dt = o.control_period_s;
  WalkingTrajectory w(o), reference(o);
  for (WalkingTrajectory* x : {&w, &reference}) {
    x->reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
    x->setCommand(PlannerCommand::goal(1.0, 0.0), 0.0);
    walkTo(*x, 0.0, 2.3, dt);
  }
  // Its merge point passes before it is installed.
  PlanRequest late = w.prepareRequest(PlannerCommand::goal(0.6, 0.4), 2.3);
  w.computePlan(late);
  EXPECT_FALSE(w.installPlan(late, late.start.t_start_s + dt));
  expectSameReferences(reference, w, 2.3, 8.0, dt);
  // Another plan took over meanwhile: a request made before, installed after that plan's start.
  w.setCommand(PlannerCommand::goal(0.8, -0.2), 2.3);
  reference.setCommand(PlannerCommand::goal(0.8, -0.2), 2.3);
  const double t_pending = w.pendingStart();
  PlanRequest old_base = w.prepareRequest(PlannerCommand::goal(0.6, 0.4), 2.3);
  ASSERT_GE(old_base.start.t_start_s, t_pending) << "the request continues the plan in effect at 2.3";
  w.computePlan(old_base);
  walkTo(w, 2.3, t_pending + dt, dt);
  walkTo(reference, 2.3, t_pending + dt, dt);
  EXPECT_FALSE(w.installPlan(old_base, t_pending + dt));
  expectSameReferences(reference, w, t_pending + dt, 10.0, dt);
  // reset() makes any request in flight stale too.
  PlanRequest before_reset = w.prepareRequest(PlannerCommand::goal(0.6, 0.4), t_pending + dt);
  w.computePlan(before_reset);
  w.reset({0, 0.08, 0}, {0, -0.08, 0}, 20.0);
  EXPECT_FALSE(w.installPlan(before_reset, 20.0));
}

TEST(PlanHandover, ComputingOnAnotherThreadLeavesThePlansInEffectAlone) {
  const auto o = shippedOptions();
  const double dt = o.control_period_s;
  WalkingTrajectory w(o), reference(o);
  for (WalkingTrajectory* x : {&w, &reference}) {
    x->reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
    x->setCommand(PlannerCommand::goal(1.0, 0.0), 0.0);
    walkTo(*x, 0.0, 1.0, dt);
  }
  // A pending plan too, so that all three slots are in use while the worker computes.
  w.setCommand(PlannerCommand::goal(1.0, 0.2), 1.0);
  reference.setCommand(PlannerCommand::goal(1.0, 0.2), 1.0);
  for (int round = 0; round < 20; ++round) {
    const PlanRequest r = w.prepareRequest(PlannerCommand::goal(0.5 + 0.02 * round, -0.3), 1.0);
    std::atomic<bool> done{false};
    std::thread worker([&] {
      w.computePlan(r);
      done.store(true, std::memory_order_release);
    });
    // The loop keeps reading the plans in effect meanwhile; they must be the reference's.
    WalkingReference a, b;
    int reads = 0;
    while (!done.load(std::memory_order_acquire) || reads < 50) {
      const double t = 1.0 + 0.01 * (reads % 500);
      w.evaluate(t, a);
      reference.evaluate(t, b);
      ASSERT_EQ(a.dcm.dcm, b.dcm.dcm) << "t = " << t;
      ASSERT_EQ(a.left.pose.x, b.left.pose.x) << "t = " << t;
      ++reads;
    }
    worker.join();
  }
  // The last request was never installed: the pending plan is still the reference's.
  expectSameReferences(reference, w, 1.0, 9.0, dt);
}

}  // namespace
}  // namespace telewalk::trajectory
