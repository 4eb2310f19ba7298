#include "trajectory/dcm_trajectory.hpp"

#include "plan_checks.hpp"
#include "trajectory/feet_trajectory.hpp"
#include "trajectory/support_polygon.hpp"
#include "trajectory/unicycle_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace telewalk::trajectory {
namespace {

struct Case {
  const char* name;
  PlannerCommand command;
  DcmTrajectory::Interpolation interpolation;
};

class DcmTrajectoryTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    UnicyclePlanner planner(planner_options);
    PlannerStart start = testing::standingStart(planner_options);
    start.choose_first_swing = true;
    planner.plan(start, GetParam().command, plan);
    dcm_options.ds_interpolation = GetParam().interpolation;
  }
  UnicyclePlanner::Options planner_options;
  DcmTrajectory::Options dcm_options;
  FootstepPlan plan;
};

TEST_P(DcmTrajectoryTest, ContinuousAtEveryPhaseBoundary) {
  DcmTrajectory dcm(dcm_options);
  const Eigen::Vector2d z0 =
      0.5 * (dcm.zmpPoint(Foot::Left, plan.left_start) + dcm.zmpPoint(Foot::Right, plan.right_start));
  dcm.compute(plan, DcmTrajectory::InitialState::atRest(z0));
  ASSERT_EQ(dcm.numPieces(), 2 * static_cast<int>(plan.steps.size()) + 2);
  const bool quintic = GetParam().interpolation == DcmTrajectory::Interpolation::Quintic;
  constexpr double tol = 1e-9;
  for (int i = 1; i < dcm.numPieces(); ++i) {
    SCOPED_TRACE("boundary " + std::to_string(i));
    const double t = dcm.pieceStart(i);
    const DcmState a = dcm.evaluatePiece(i - 1, t), b = dcm.evaluatePiece(i, t);
    EXPECT_LT((a.dcm - b.dcm).norm(), tol);
    EXPECT_LT((a.dcm_velocity - b.dcm_velocity).norm(), tol);
    EXPECT_LT((a.zmp - b.zmp).norm(), tol);
    EXPECT_LT((a.com - b.com).norm(), tol);
    EXPECT_LT((a.com_velocity - b.com_velocity).norm(), tol);
    EXPECT_LT((a.com_acceleration - b.com_acceleration).norm(), tol);
    if (quintic) {
      EXPECT_LT((a.dcm_acceleration - b.dcm_acceleration).norm(), tol);
      EXPECT_LT((a.zmp_velocity - b.zmp_velocity).norm(), tol);
    }
  }
  // Starts at the initial state, ends at rest at the final mid-feet ZMP point.
  const DcmState s0 = dcm.evaluate(plan.t_start_s);
  EXPECT_LT((s0.dcm - z0).norm(), tol);
  EXPECT_LT(s0.dcm_velocity.norm(), tol);
  const int n = static_cast<int>(plan.steps.size());
  const Eigen::Vector2d z_end = 0.5 * (dcm.zmpPoint(Foot::Left, plan.poseAfter(Foot::Left, n)) +
                                       dcm.zmpPoint(Foot::Right, plan.poseAfter(Foot::Right, n)));
  const DcmState se = dcm.evaluate(plan.t_end_s + 10.0);
  EXPECT_LT((se.dcm - z_end).norm(), tol);
  EXPECT_LT(se.dcm_velocity.norm(), tol);
  EXPECT_LT((se.com - z_end).norm(), 1e-6);
}

// The cubic double support's ZMP-rate jump, on the cubic plans that take steps (instantiated below).
class CubicDcmTrajectoryTest : public DcmTrajectoryTest {};

TEST_P(CubicDcmTrajectoryTest, CubicZmpRateJumpsOnlyWhereDocumented) {
  ASSERT_EQ(GetParam().interpolation, DcmTrajectory::Interpolation::Cubic);
  ASSERT_FALSE(plan.steps.empty());
  DcmTrajectory dcm(dcm_options);
  dcm.compute(plan, DcmTrajectory::InitialState::atRest({0.015, 0.0}));
  // The paper's cubic matches position and velocity only: the ZMP rate is discontinuous at the
  // double-support ends. Measured so the limitation is visible, not hidden.
  double largest = 0.0;
  for (int i = 1; i < dcm.numPieces(); ++i) {
    const double t = dcm.pieceStart(i);
    largest = std::max(largest, (dcm.evaluatePiece(i - 1, t).zmp_velocity - dcm.evaluatePiece(i, t).zmp_velocity).norm());
  }
  EXPECT_GT(largest, 1e-3);
}

TEST_P(DcmTrajectoryTest, ObeysTheLipmAndKeepsTheZmpInTheSupportPolygon) {
  DcmTrajectory dcm(dcm_options);
  const Eigen::Vector2d z0 =
      0.5 * (dcm.zmpPoint(Foot::Left, plan.left_start) + dcm.zmpPoint(Foot::Right, plan.right_start));
  dcm.compute(plan, DcmTrajectory::InitialState::atRest(z0));
  const double w = dcm.omega(), h = 1e-6;
  const SoleBox sole;
  const SoleBox zmp_box = FeetTrajectory::Options{}.zmp_box;
  SupportPolygon poly, box_poly;
  double worst = -1.0, worst_box = -1.0;
  for (double t = plan.t_start_s; t < plan.t_end_s + 0.5; t += 0.001) {
    const DcmState s = dcm.evaluate(t);
    // Independent identities by central differences of evaluate().
    const DcmState sp = dcm.evaluate(t + h), sm = dcm.evaluate(t - h);
    if (t - h > plan.t_start_s) {
      EXPECT_NEAR(((sp.com - sm.com) / (2 * h) - s.com_velocity).norm(), 0.0, 1e-6);
      EXPECT_NEAR(((sp.dcm - sm.dcm) / (2 * h) - s.dcm_velocity).norm(), 0.0, 1e-6);
    }
    EXPECT_NEAR((s.com + s.com_velocity / w - s.dcm).norm(), 0.0, 1e-12);
    EXPECT_NEAR((s.com_acceleration - w * w * (s.com - s.zmp)).norm(), 0.0, 1e-9);
    const ContactState c = plan.contactAt(t);
    poly.setFromFeet(sole, c.left_in_contact ? &c.left : nullptr, c.right_in_contact ? &c.right : nullptr);
    worst = std::max(worst, poly.violation(s.zmp));
    box_poly.setFromFeet(zmp_box, c.left_in_contact ? &c.left : nullptr, c.right_in_contact ? &c.right : nullptr);
    worst_box = std::max(worst_box, box_poly.violation(s.zmp));
  }
  EXPECT_LE(worst, 0.0) << "ZMP reference leaves the support polygon by " << worst << " m";
  EXPECT_LE(worst_box, 0.0) << "ZMP reference leaves the (conservative) ZMP box polygon by " << worst_box << " m";
}

INSTANTIATE_TEST_SUITE_P(
    Plans, DcmTrajectoryTest,
    ::testing::Values(Case{"straight_cubic", PlannerCommand::goal(1.0, 0.0), DcmTrajectory::Interpolation::Cubic},
                      Case{"straight_quintic", PlannerCommand::goal(1.0, 0.0), DcmTrajectory::Interpolation::Quintic},
                      Case{"curved_cubic", PlannerCommand::velocity(0.1, 0.15), DcmTrajectory::Interpolation::Cubic},
                      Case{"curved_quintic", PlannerCommand::velocity(0.1, 0.15), DcmTrajectory::Interpolation::Quintic},
                      Case{"lateral_cubic", PlannerCommand::goal(0.0, 0.6), DcmTrajectory::Interpolation::Cubic},
                      Case{"turn_cubic", PlannerCommand::velocity(0.0, 0.3, 3.0), DcmTrajectory::Interpolation::Cubic},
                      Case{"turn_quintic", PlannerCommand::velocity(0.0, 0.3, 3.0), DcmTrajectory::Interpolation::Quintic},
                      Case{"stop_cubic", PlannerCommand::stop(), DcmTrajectory::Interpolation::Cubic}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

INSTANTIATE_TEST_SUITE_P(
    Plans, CubicDcmTrajectoryTest,
    ::testing::Values(Case{"straight_cubic", PlannerCommand::goal(1.0, 0.0), DcmTrajectory::Interpolation::Cubic},
                      Case{"curved_cubic", PlannerCommand::velocity(0.1, 0.15), DcmTrajectory::Interpolation::Cubic},
                      Case{"lateral_cubic", PlannerCommand::goal(0.0, 0.6), DcmTrajectory::Interpolation::Cubic},
                      Case{"turn_cubic", PlannerCommand::velocity(0.0, 0.3, 3.0), DcmTrajectory::Interpolation::Cubic}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace telewalk::trajectory
