// The dynamics of model/dynamics.hpp against identities that need no other engine: M symmetric positive
// definite; inverse dynamics linear in nu_dot with M as its slope; gravity's share of h on the base rows
// equal to the weight at the CoM; the kinetic energy 1/2 nu' M nu equal to the sum of the bodies' own
// energies from the kinematics (frame Jacobians at each body's CoM). Simbody's agreement is in
// tests/sim/simbody_crosscheck_test.cpp.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "model/dynamics.hpp"
#include "model/robot_description.hpp"

namespace telewalk::model {
namespace {

Eigen::VectorXd randomVector(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

struct Fixture : ::testing::Test {
  RobotDescription robot = RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const RobotModel& m = robot.model;
  RobotData kin{m};
  DynamicsData dyn{m};
  Eigen::MatrixXd M{m.nv(), m.nv()};
  std::mt19937 rng{7};

  Eigen::Isometry3d pose() {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d w = randomVector(3, rng, 1.0);
    X.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    X.translation() = randomVector(3, rng, 1.0);
    return X;
  }
};

TEST_F(Fixture, MassMatrixIsSymmetricPositiveDefinite) {
  for (int k = 0; k < 10; ++k) {
    forwardKinematics(m, kin, pose(), robot.home_posture + randomVector(m.nJoints(), rng, 0.3));
    massMatrix(m, kin, dyn, M);
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success);
    // The base's translational block is the total mass times the identity.
    EXPECT_LT((M.topLeftCorner<3, 3>() - m.totalMass() * Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST_F(Fixture, InverseDynamicsIsMassMatrixTimesAccelerationPlusBias) {
  Eigen::VectorXd h(m.nv()), tau(m.nv());
  for (int k = 0; k < 10; ++k) {
    forwardKinematics(m, kin, pose(), robot.home_posture + randomVector(m.nJoints(), rng, 0.3));
    const Eigen::VectorXd nu = randomVector(m.nv(), rng, 1.0), nu_dot = randomVector(m.nv(), rng, 5.0);
    massMatrix(m, kin, dyn, M);
    biasForces(m, kin, dyn, nu, kStandardGravity, h);
    inverseDynamics(m, kin, dyn, nu, nu_dot, kStandardGravity, tau);
    EXPECT_LT((tau - (M * nu_dot + h)).cwiseAbs().maxCoeff(), 1e-10 * (1 + tau.cwiseAbs().maxCoeff()));
  }
}

TEST_F(Fixture, GravityOnTheBaseRowsIsTheWeightAtTheCom) {
  Eigen::VectorXd h(m.nv());
  const Eigen::Isometry3d X = pose();
  forwardKinematics(m, kin, X, robot.home_posture);
  biasForces(m, kin, dyn, Eigen::VectorXd::Zero(m.nv()), kStandardGravity, h);
  const Eigen::Vector3d weight(0, 0, m.totalMass() * kStandardGravity);  // what must hold the robot up
  EXPECT_LT((h.head<3>() - weight).norm(), 1e-10);
  EXPECT_LT((h.segment<3>(3) - (centerOfMass(kin) - X.translation()).cross(weight)).norm(), 1e-10);
}

TEST_F(Fixture, KineticEnergyMatchesTheBodiesOwn) {
  Eigen::MatrixXd J(6, m.nv());
  for (int k = 0; k < 5; ++k) {
    forwardKinematics(m, kin, pose(), robot.home_posture + randomVector(m.nJoints(), rng, 0.3));
    const Eigen::VectorXd nu = randomVector(m.nv(), rng, 1.0);
    massMatrix(m, kin, dyn, M);
    forwardVelocities(m, kin, nu);
    double energy = 0;
    for (int b = 0; b < m.nBodies(); ++b) {
      const Body& body = m.body(b);
      const Eigen::Vector3d r = kin.R_WB[b] * body.com_B;
      const Eigen::Vector3d v_com = kin.v_origin_W[b] + kin.omega_W[b].cross(r);
      const Eigen::Matrix3d I_W = kin.R_WB[b] * body.inertia_com_B * kin.R_WB[b].transpose();
      energy += 0.5 * body.mass * v_com.squaredNorm() + 0.5 * kin.omega_W[b].dot(I_W * kin.omega_W[b]);
    }
    EXPECT_NEAR(0.5 * nu.dot(M * nu), energy, 1e-10 * energy);
  }
}

}  // namespace
}  // namespace telewalk::model
