// Kinematics checked against independent identities: finite differences of poses for the frame and
// CoM Jacobians and for J_dot nu, invariance of body-relative quantities under a change of base pose,
// and the merging of fixed/locked joints against the same URDF with those joints controlled.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "support/random_urdf.hpp"

namespace telewalk::model {
namespace {

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-16) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

struct Config {
  Eigen::Isometry3d X_WB;
  Eigen::VectorXd s;
};

Config randomConfig(const RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Config c{Eigen::Isometry3d::Identity(), Eigen::VectorXd(m.nJoints())};
  c.X_WB.linear() = expSO3(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0);
  c.X_WB.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int j = 0; j < m.nJoints(); ++j) {
    const auto& jt = m.joint(j);
    const double lo = std::isfinite(jt.lower) ? jt.lower : -3.0, hi = std::isfinite(jt.upper) ? jt.upper : 3.0;
    c.s[j] = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
  }
  return c;
}

// The configuration reached by moving along nu for time t (mixed representation, nu constant).
Config integrate(const Config& c, const Eigen::VectorXd& nu, double t) {
  Config out = c;
  out.X_WB.translation() += t * nu.head<3>();
  out.X_WB.linear() = expSO3(t * nu.segment<3>(3)) * c.X_WB.linear();
  out.s += t * nu.tail(c.s.size());
  return out;
}

Eigen::VectorXd randomVector(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

void checkDerivatives(const RobotModel& m, unsigned seed, int samples) {
  std::mt19937 rng(seed);
  RobotData d(m);
  Eigen::MatrixXd J(6, m.nv()), Jc(3, m.nv()), Jp(6, m.nv()), Jm(6, m.nv()), Jcp(3, m.nv()), Jcm(3, m.nv());
  const double h = 1e-6;
  for (int k = 0; k < samples; ++k) {
    const Config c = randomConfig(m, rng);
    const Eigen::VectorXd nu = randomVector(m.nv(), rng);
    const Config cp = integrate(c, nu, h), cm = integrate(c, nu, -h);
    for (int f = 0; f < m.nFrames(); ++f) {
      forwardKinematics(m, d, c.X_WB, c.s);
      frameJacobian(m, d, f, J);
      forwardVelocities(m, d, nu);
      const Eigen::Matrix<double, 6, 1> bias = frameBiasAcceleration(m, d, f);
      forwardKinematics(m, d, cp.X_WB, cp.s);
      const Eigen::Isometry3d Xp = framePose(m, d, f);
      frameJacobian(m, d, f, Jp);
      forwardKinematics(m, d, cm.X_WB, cm.s);
      const Eigen::Isometry3d Xm = framePose(m, d, f);
      frameJacobian(m, d, f, Jm);
      const Eigen::Vector3d v_fd = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::Vector3d w_fd = logSO3(Xp.linear() * Xm.linear().transpose()) / (2 * h);
      const Eigen::Matrix<double, 6, 1> Jnu = J * nu;
      EXPECT_LT((Jnu.head<3>() - v_fd).norm(), 1e-6 * (1 + v_fd.norm())) << m.frame(f).name;
      EXPECT_LT((Jnu.tail<3>() - w_fd).norm(), 1e-6 * (1 + w_fd.norm())) << m.frame(f).name;
      const Eigen::Matrix<double, 6, 1> bias_fd = (Jp * nu - Jm * nu) / (2 * h);
      EXPECT_LT((bias - bias_fd).norm(), 1e-5 * (1 + bias_fd.norm())) << m.frame(f).name;
    }
    // CoM
    forwardKinematics(m, d, c.X_WB, c.s);
    comJacobian(m, d, Jc);
    forwardVelocities(m, d, nu);
    const Eigen::Vector3d cbias = comBiasAcceleration(m, d);
    forwardKinematics(m, d, cp.X_WB, cp.s);
    const Eigen::Vector3d comp = centerOfMass(d);
    comJacobian(m, d, Jcp);
    forwardKinematics(m, d, cm.X_WB, cm.s);
    const Eigen::Vector3d comm = centerOfMass(d);
    comJacobian(m, d, Jcm);
    const Eigen::Vector3d vc_fd = (comp - comm) / (2 * h);
    EXPECT_LT((Jc * nu - vc_fd).norm(), 1e-6 * (1 + vc_fd.norm()));
    const Eigen::Vector3d cb_fd = (Jcp * nu - Jcm * nu) / (2 * h);
    EXPECT_LT((cbias - cb_fd).norm(), 1e-5 * (1 + cb_fd.norm()));
  }
}

TEST(Kinematics, RandomTreesMatchFiniteDifferences) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto urdf = testing::makeRandomUrdf(seed, 14);
    const RobotModel m = RobotModel::fromUrdfString(urdf.xml);
    ASSERT_EQ(m.nJoints(), static_cast<int>(urdf.movable_joints.size()));
    ASSERT_EQ(m.nFrames(), static_cast<int>(urdf.links.size()));
    checkDerivatives(m, 100 + seed, 3);
  }
}

TEST(Kinematics, IcubModelMatchesFiniteDifferences) {
  const RobotDescription robot = RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  checkDerivatives(robot.model, 7, 3);
}

TEST(Kinematics, LockedJointsMergeLikeControlledJointsHeldStill) {
  // The same URDF twice: once with every movable joint controlled, once with half of them locked at
  // the values the first model is given. Every frame must land in the same place, and the mass and
  // CoM must agree: this checks the merging of frames and inertias.
  for (unsigned seed = 11; seed <= 15; ++seed) {
    const auto urdf = testing::makeRandomUrdf(seed, 16);
    const RobotModel full = RobotModel::fromUrdfString(urdf.xml);
    std::mt19937 rng(seed);
    const Config c = randomConfig(full, rng);
    ModelOptions opt;
    for (std::size_t i = 0; i < urdf.movable_joints.size(); ++i) {
      const std::string& name = urdf.movable_joints[i];
      if (i % 2 == 0)
        opt.controlled_joints.push_back(name);
      else
        opt.locked_joint_positions[name] = c.s[full.jointIndex(name)];
    }
    const RobotModel reduced = RobotModel::fromUrdfString(urdf.xml, opt);
    Eigen::VectorXd s_reduced(reduced.nJoints());
    for (int j = 0; j < reduced.nJoints(); ++j) s_reduced[j] = c.s[full.jointIndex(reduced.joint(j).name)];
    RobotData df(full), dr(reduced);
    forwardKinematics(full, df, c.X_WB, c.s);
    forwardKinematics(reduced, dr, c.X_WB, s_reduced);
    EXPECT_NEAR(full.totalMass(), reduced.totalMass(), 1e-12);
    EXPECT_LT((centerOfMass(df) - centerOfMass(dr)).norm(), 1e-12);
    for (int f = 0; f < full.nFrames(); ++f) {
      const int g = reduced.frameIndex(full.frame(f).name);
      const Eigen::Isometry3d A = framePose(full, df, f), B = framePose(reduced, dr, g);
      EXPECT_LT((A.matrix() - B.matrix()).norm(), 1e-12) << full.frame(f).name;
    }
  }
}

TEST(Kinematics, BaseMotionMovesEverythingRigidly) {
  const RobotDescription robot = RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const RobotModel& m = robot.model;
  RobotData d(m);
  std::mt19937 rng(3);
  const Config c = randomConfig(m, rng);
  forwardKinematics(m, d, Eigen::Isometry3d::Identity(), c.s);
  const Eigen::Vector3d com0 = centerOfMass(d);
  std::vector<Eigen::Isometry3d> X0;
  for (int f = 0; f < m.nFrames(); ++f) X0.push_back(framePose(m, d, f));
  forwardKinematics(m, d, c.X_WB, c.s);
  EXPECT_LT((centerOfMass(d) - c.X_WB * com0).norm(), 1e-12);
  for (int f = 0; f < m.nFrames(); ++f)
    EXPECT_LT(((c.X_WB * X0[f]).matrix() - framePose(m, d, f).matrix()).norm(), 1e-12);
}

TEST(Kinematics, CustomJointOrderIsRespected) {
  const auto urdf = testing::makeRandomUrdf(21, 10);
  ModelOptions opt;
  opt.controlled_joints.assign(urdf.movable_joints.rbegin(), urdf.movable_joints.rend());
  const RobotModel m = RobotModel::fromUrdfString(urdf.xml, opt);
  for (int j = 0; j < m.nJoints(); ++j) EXPECT_EQ(m.joint(j).name, opt.controlled_joints[j]);
  checkDerivatives(m, 5, 2);
}

TEST(RobotModel, RejectsBadUrdfs) {
  const auto urdf = testing::makeRandomUrdf(3, 6);
  EXPECT_THROW(RobotModel::fromUrdfString("<robot name='x'><link name='a'>", {}), ModelError);
  EXPECT_THROW(RobotModel::fromUrdfString("<robot name='x'></robot>", {}), ModelError);
  ModelOptions bad;
  bad.controlled_joints = {"no_such_joint"};
  EXPECT_THROW(RobotModel::fromUrdfString(urdf.xml, bad), ModelError);
  ModelOptions twice;
  twice.controlled_joints = {urdf.movable_joints[0], urdf.movable_joints[0]};
  EXPECT_THROW(RobotModel::fromUrdfString(urdf.xml, twice), ModelError);
  try {
    RobotModel::fromUrdfString("<robot name='x'>\n<link name='a'>\n</robot>", {}, "bad.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf:"), std::string::npos) << e.what();
  }
  // A floating joint inside the tree is not a humanoid we can handle: say so.
  const std::string floating =
      "<robot name='f'><link name='a'/><link name='b'/><joint name='j' type='floating'>"
      "<parent link='a'/><child link='b'/></joint></robot>";
  EXPECT_THROW(RobotModel::fromUrdfString(floating, {}), ModelError);
}

}  // namespace
}  // namespace telewalk::model
