// The torque-level whole-body QP on the standing iCub: its solution obeys the equations of motion as
// Simbody computes them (mass matrix and bias forces from calcM and the residual forces, an independent
// implementation), the forces stay in their friction pyramids with the load on the feet that the plan
// says are in contact, the torques stay inside their limits, inequality work appears where it must
// (single support, a ZMP demanded at the sole's edge, tight torque limits), and every backend agrees.
#include <gtest/gtest.h>

#include "control/walking_controller.hpp"
#include "control/whole_body/torque_qp.hpp"
#include "io/config.hpp"
#include "model/dynamics.hpp"
#include "sim/simbody_reference.hpp"
#include "solvers/registry.hpp"
#include "whole_body_qp_fixture.hpp"

namespace telewalk::control {
namespace {

struct TorqueFixture : Fixture {
  Eigen::VectorXd nu = Eigen::VectorXd::Zero(robot.model.nv());
  TorqueFixture() { ref.zmp = ref.com_position.head<2>(); }
  const qp::QpResult& solve(TorqueWholeBodyQp& qp) {
    model::forwardKinematics(robot.model, data, X_WB, s);
    model::forwardVelocities(robot.model, data, nu);
    return qp.solve(data, s, nu, ref, 0.01);
  }
  // M nu_dot + h - (0; tau) - J_c' f with Simbody's M and h (and the motors' reflected inertia): the
  // dynamics residual of a solution [N or N m].
  double dynamicsResidual(const TorqueWholeBodyQp& qp) {
    sim::SimbodyReference simbody(robot.urdf_path, robot.options, robot.model);
    simbody.setState(X_WB, s, &nu);
    // Simbody's rigid bodies plus the motors' reflected inertia of the robot TOML (the QP models it;
    // at nu = 0 the friction terms vanish).
    Eigen::MatrixXd M = simbody.massMatrix();
    const int n = robot.model.nJoints();
    for (int j = 0; j < n; ++j)
      if (robot.joint_group[j] >= 0) M(6 + j, 6 + j) += robot.groups[robot.joint_group[j]].reflected_inertia_kgm2;
    Eigen::VectorXd generalized = M * qp.accelerations() + simbody.biasForces(model::kStandardGravity);
    generalized.tail(robot.model.nJoints()) -= qp.torques();
    Eigen::MatrixXd J(6, robot.model.nv());
    const int sole[2] = {robot.frames.left_sole, robot.frames.right_sole};
    for (int foot = 0; foot < 2; ++foot) {
      model::frameJacobian(robot.model, data, sole[foot], J);
      const Eigen::Isometry3d X = model::framePose(robot.model, data, sole[foot]);
      const model::SoleRectangle& r = robot.contact.sole[foot];
      const Eigen::Vector3d corners[4] = {{r.x_min, r.y_min, r.z}, {r.x_max, r.y_min, r.z}, {r.x_max, r.y_max, r.z},
                                          {r.x_min, r.y_max, r.z}};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d f = qp.forces().segment<3>(3 * (4 * foot + k));
        const Eigen::Vector3d arm = X.linear() * corners[k];
        // A force f at the corner: a force f and a moment arm x f at the sole origin.
        generalized -= J.topRows<3>().transpose() * f + J.bottomRows<3>().transpose() * arm.cross(f);
      }
    }
    return generalized.cwiseAbs().maxCoeff();
  }
};

double footLoad(const TorqueWholeBodyQp& qp, int foot) {
  double fz = 0;
  for (int k = 0; k < 4; ++k) fz += qp.forces()[3 * (4 * foot + k) + 2];
  return fz;
}

TEST(TorqueQp, StandingTheFeetCarryTheWeightAndTheDynamicsHold) {
  TorqueFixture f;
  TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  EXPECT_EQ(qp.numVariables(), f.robot.model.nv() + 24);
  const auto& r = f.solve(qp);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  const double weight = f.robot.model.totalMass() * model::kStandardGravity;
  EXPECT_NEAR(footLoad(qp, 0) + footLoad(qp, 1), weight, 1e-3 * weight);
  EXPECT_GT(footLoad(qp, 0), 0.3 * weight);  // both feet share it
  EXPECT_GT(footLoad(qp, 1), 0.3 * weight);
  EXPECT_LT(qp.accelerations().cwiseAbs().maxCoeff(), 1e-3);  // at rest on its references: no motion
  EXPECT_LT(f.dynamicsResidual(qp), 1e-6);
  const TorqueQpStatistics& st = qp.statistics();
  EXPECT_LE(st.max_friction_ratio, 1.0 + 1e-9);
  EXPECT_LE(st.max_torque_ratio, 1.0 + 1e-9);
  EXPECT_GT(st.max_torque_ratio, 0.0);  // gravity needs torque at the knees and hips
}

TEST(TorqueQp, SingleSupportPutsEveryNewtonOnTheStanceFoot) {
  TorqueFixture f;
  TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  f.ref.right_contact = false;
  // The ZMP over the left sole: the LIP term pulls the CoM there.
  f.ref.zmp = model::framePose(f.robot.model, f.data, f.robot.frames.left_sole).translation().head<2>();
  const auto& r = f.solve(qp);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  EXPECT_NEAR(footLoad(qp, 1), 0.0, 1e-9);
  EXPECT_LT(qp.forces().segment<12>(12).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(footLoad(qp, 0), 0.5 * f.robot.model.totalMass() * model::kStandardGravity);
  EXPECT_LT(f.dynamicsResidual(qp), 1e-6);
  EXPECT_LE(qp.statistics().max_friction_ratio, 1.0 + 1e-9);
}

TEST(TorqueQp, AZmpBeyondTheSolesPutsTheCopOnTheEdge) {
  TorqueFixture f;
  TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  f.ref.zmp.x() += 0.3;  // far ahead of the toes: the CoM task asks for more than the contacts give
  const auto& r = f.solve(qp);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  const TorqueQpStatistics& st = qp.statistics();
  EXPECT_GE(st.active_inequalities, 4);  // the heel corners at their minimum normal force (at least)
  // Every corner's normal force (along its sole's normal) at or above its minimum: the CoP stays inside
  // both soles.
  const double f_min = qp.params().min_normal_force_n / 4;
  const int sole[2] = {f.robot.frames.left_sole, f.robot.frames.right_sole};
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d n = model::framePose(f.robot.model, f.data, sole[c / 4]).linear().col(2);
    EXPECT_GE(qp.forces().segment<3>(3 * c).dot(n), f_min - 1e-9) << c;
  }
  EXPECT_LT(f.dynamicsResidual(qp), 1e-6);
}

// Friction binds: on ice (mu 0.02) a CoM 5 cm off its reference asks for more horizontal force than
// the contacts can give. Every corner's force, computed here in its sole's frame, stays inside the
// cone, and some reach the pyramid's facets (issue 29's mutation check: dropping the friction rows
// failed no test before).
TEST(TorqueQp, OnIceTheForcesStayInTheirFrictionCones) {
  TorqueFixture f;
  f.robot.contact.friction = 0.02;
  TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  f.ref.com_position.x() += 0.05;
  f.ref.zmp = f.ref.com_position.head<2>();
  const auto& r = f.solve(qp);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  const int sole[2] = {f.robot.frames.left_sole, f.robot.frames.right_sole};
  double worst = 0, horizontal = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Matrix3d R = model::framePose(f.robot.model, f.data, sole[c / 4]).linear();
    const Eigen::Vector3d local = R.transpose() * qp.forces().segment<3>(3 * c);
    ASSERT_GT(local.z(), 0.0) << c;
    worst = std::max(worst, local.head<2>().norm() / (0.02 * local.z()));
    horizontal += (R * Eigen::Vector3d(local.x(), local.y(), 0)).x();
  }
  EXPECT_LE(worst, 1.0 + 1e-9);
  EXPECT_GT(worst, 0.5) << "friction was not in play";
  EXPECT_GT(std::abs(horizontal), 1.0) << "no horizontal force asked for";
  EXPECT_GT(qp.statistics().active_inequalities, 0);
  EXPECT_LT(f.dynamicsResidual(qp), 1e-6);
}

TEST(TorqueQp, TightTorqueLimitsHold) {
  TorqueFixture f;
  f.robot.effort_limits *= 0.0;
  f.robot.effort_limits.array() += 4.0;  // 4 N m everywhere: less than the standing knee needs unaided
  TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver("active-set"));
  f.ref.com_position.z() -= 0.05;
  const auto& r = f.solve(qp);
  ASSERT_TRUE(r.isSolutionUsable()) << r.message;
  EXPECT_LE(qp.torques().cwiseAbs().maxCoeff(), 4.0 * qp.params().torque_limit_scale + 1e-6);
  EXPECT_GT(qp.statistics().active_inequalities, 0);
  EXPECT_LT(f.dynamicsResidual(qp), 1e-6);
}

TEST(TorqueQp, EveryBackendFindsTheSameSolution) {
  TorqueFixture f;
  f.ref.right_contact = false;  // the right foot's forces are fixed at zero (lb == ub)
  f.ref.com_position += Eigen::Vector3d(0.01, 0.02, -0.01);
  f.ref.zmp = model::framePose(f.robot.model, f.data, f.robot.frames.left_sole).translation().head<2>();
  TorqueWholeBodyQp reference(f.robot, {}, qp::makeSolver("active-set"));
  ASSERT_TRUE(f.solve(reference).isSolutionUsable());
  const double objective = reference.result().objective;
  for (const char* name : {"ipopt", "nlopt-slsqp", "ceres"}) {
    SCOPED_TRACE(name);
    TorqueWholeBodyQp qp(f.robot, {}, qp::makeSolver(name));
    const auto& r = f.solve(qp);
    if (std::string_view(name) == "ipopt" && !r.isSolutionUsable()) {
      // Measured 2026-12-21: Ipopt stops at its tol 1e-9 (scaled) with a relative dual residual of
      // 6e-6, which the project's check refuses: a refusal, never a wrong "solved"; its point is right.
      EXPECT_EQ(r.status, qp::QpStatus::NumericalFailure) << r.message;
      EXPECT_NEAR(r.objective, objective, 1e-6 * (1 + std::abs(objective)));
      continue;
    }
    ASSERT_TRUE(r.isSolutionUsable()) << toString(r.status) << ": " << r.message;
    // The minimiser is unique (H positive definite) but flat along the internal forces between corners
    // (weight 1e-7): the same objective, and the same resultant force on each foot to 1 N of ~320 N.
    EXPECT_NEAR(r.objective, objective, 1e-6 * (1 + std::abs(objective)));
    for (int foot = 0; foot < 2; ++foot) {
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) {
        a += qp.forces().segment<3>(3 * (4 * foot + k));
        b += reference.forces().segment<3>(3 * (4 * foot + k));
      }
      EXPECT_LT((a - b).norm(), 1.0) << "foot " << foot;
    }
  }
}

}  // namespace
}  // namespace telewalk::control

namespace telewalk::control {
namespace {

// [whole_body] and [whole_body_torque] at load: the mode is one of two words, and a gain whose time
// scale is too close to the control period is refused at its key (file, line, key), not run.
TEST(TorqueQpConfig, TheModeAndTheGainsAreValidatedAgainstThePeriod) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  auto load = [&](const std::string& text) {
    const auto cfg = io::ConfigFile::parse("[walking]\ncontrol_period_s = 0.01\n" + text, "walk.toml");
    return WalkingControllerOptions::fromConfig(cfg.root(), robot);
  };
  EXPECT_EQ(load("").whole_body_mode, WholeBodyMode::Velocity);
  EXPECT_EQ(load("[whole_body]\nmode = \"torque\"\n").whole_body_mode, WholeBodyMode::Torque);
  EXPECT_EQ(load("[whole_body_torque]\nfoot_kd = 99.0\n").whole_body_torque.foot_kd, 99.0);
  auto refusedAt = [&](const std::string& text) {
    try {
      load(text);
    } catch (const io::ConfigError& e) {
      return e.key() + "@" + std::to_string(e.line());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusedAt("[whole_body]\nmode = \"force\"\n"), "whole_body.mode@4");
  EXPECT_EQ(refusedAt("[whole_body_torque]\nfoot_kd = 100.0\n"), "whole_body_torque.foot_kd@4");   // kd dt = 1
  EXPECT_EQ(refusedAt("[whole_body_torque]\ncom_kp = 2500.0\n"), "whole_body_torque.com_kp@4");    // kp dt^2 = 0.25
  EXPECT_EQ(refusedAt("[whole_body_torque]\ncontact_kd = 150.0\n"), "whole_body_torque.contact_kd@4");
  EXPECT_EQ(refusedAt("[whole_body_torque]\ncom_kp = inf\n"), "whole_body_torque.com_kp@4");
  EXPECT_EQ(refusedAt("[whole_body_torque]\nswing_foot_weight = 0.0\n"), "whole_body_torque.swing_foot_weight@4");
}

}  // namespace
}  // namespace telewalk::control
