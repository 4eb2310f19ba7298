// The per-cycle update of the simplified-model layer allocates nothing, with either DCM controller,
// across contact changes (the MPC rewrites its constraint rows in place) and replans.
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace telewalk::control {
namespace {

void expectNoAllocation(SimplifiedModelController::Type type, double period) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  WalkingLayersOptions o = loadWalkingLayers(file.root());
  o.control.type = type;
  o.trajectory.control_period_s = period;
  trajectory::WalkingTrajectory walk(o.trajectory);
  walk.reset({0, 0.08, 0}, {0, -0.08, 0}, 0.0);
  SimplifiedModelController ctrl(o.control, o.trajectory);
  trajectory::WalkingReference ref;
  walk.evaluate(0.0, ref);
  SimplifiedModelMeasurement m{ref.dcm.com, ref.dcm.com_velocity, ref.dcm.zmp};
  ctrl.reset(m);
  walk.setCommand(trajectory::PlannerCommand::velocity(0.1, 0.1), 0.0);
  std::size_t allocations = 0;
  int phase_changes = 0, last_phase = -1;
  const int cycles = static_cast<int>(4.0 / period);
  for (int k = 0; k < cycles; ++k) {
    const double t = k * period;
    if (k == cycles / 2) walk.setCommand(trajectory::PlannerCommand::goal(0.5, 0.2), t);  // replan: may allocate
    telewalk::testing::AllocationCounter counter;
    walk.advance(t);
    const WholeBodyReference& out = ctrl.update(t, walk, m);
    allocations += counter.count();
    if (counter.count()) std::printf("%zu allocations at cycle %d (t = %.3f s)\n", counter.count(), k, t);
    // A slightly perturbed plant state, so the controllers do real work.
    walk.evaluate(t, ref);
    m.com_W = ref.dcm.com + Eigen::Vector2d(0.002, -0.001);
    m.com_velocity_W = ref.dcm.com_velocity;
    m.zmp_W = out.zmp_W;
    ASSERT_TRUE(out.solver_ok);
    if (ref.phase != last_phase) ++phase_changes;
    last_phase = ref.phase;
  }
  EXPECT_GT(phase_changes, 6);
  EXPECT_EQ(allocations, 0u);
}

TEST(SimplifiedModelAlloc, InstantaneousCycleAllocatesNothing) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  expectNoAllocation(SimplifiedModelController::Type::Instantaneous, 0.01);
  expectNoAllocation(SimplifiedModelController::Type::Instantaneous, 0.001);
}

TEST(SimplifiedModelAlloc, MpcCycleAllocatesNothing) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  expectNoAllocation(SimplifiedModelController::Type::Mpc, 0.01);
}

}  // namespace
}  // namespace telewalk::control
