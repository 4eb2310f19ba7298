// src/model against Simbody built link by link from the same URDF (fixed and locked joints as
// welds, so Simbody does its own merging): frame poses, frame Jacobians, CoM, CoM Jacobian, mass and
// the bias accelerations J_dot nu, at many random configurations, to 1e-10; and the dynamics (mass matrix
// by CRBA, bias forces C nu + g by RNEA, model/dynamics.hpp) against Simbody's calcM and residual forces,
// to 1e-9 relative.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"
#include "sim/simbody_reference.hpp"
#include "support/random_urdf.hpp"

namespace telewalk {
namespace {

using model::RobotModel;

constexpr double kTol = 1e-10;
constexpr double kDynamicsTol = 1e-9;  // relative to the largest entry; measured ~1e-14 (2026-12-21)

Eigen::VectorXd randomVector(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Eigen::Isometry3d randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  X.translation() << u(rng), u(rng), 1 + u(rng);
  return X;
}

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

struct Compared {
  int frames = 0, configurations = 0;
};

Compared compareWithSimbody(const std::filesystem::path& urdf, const model::ModelOptions& options,
                            const std::vector<std::string>& frame_names, unsigned seed, int samples) {
  const RobotModel m = RobotModel::fromUrdfFile(urdf, options);
  sim::SimbodyReference ref(urdf, options, m);
  model::RobotData d(m);
  model::DynamicsData dyn(m);
  Eigen::MatrixXd M(m.nv(), m.nv());
  Eigen::VectorXd h(m.nv());
  std::mt19937 rng(seed);
  Eigen::MatrixXd J(6, m.nv()), Jc(3, m.nv());
  Compared c;
  EXPECT_NEAR(m.totalMass(), ref.totalMass(), kTol * std::max(1.0, ref.totalMass()));
  for (int k = 0; k < samples; ++k) {
    const Eigen::Isometry3d X_WB = randomPose(rng);
    Eigen::VectorXd s = randomVector(m.nJoints(), rng, 1.5);
    for (int j = 0; j < m.nJoints(); ++j) {
      const auto& jt = m.joint(j);
      if (std::isfinite(jt.lower)) s[j] = std::clamp(s[j], jt.lower, jt.upper);
    }
    const Eigen::VectorXd nu = randomVector(m.nv(), rng, 1.0);
    ref.setState(X_WB, s, &nu);
    model::forwardKinematics(m, d, X_WB, s);
    model::forwardVelocities(m, d, nu);
    EXPECT_LT(relErr(model::centerOfMass(d), ref.centerOfMass()), kTol);
    model::comJacobian(m, d, Jc);
    EXPECT_LT(relErr(Jc, ref.comJacobian()), kTol);
    EXPECT_LT(relErr(model::comBiasAcceleration(m, d), ref.comBiasAcceleration()), kTol);
    for (const std::string& name : frame_names) {
      const int f = m.frameIndex(name);
      EXPECT_LT(relErr(model::framePose(m, d, f).matrix(), ref.framePose(name).matrix()), kTol) << name;
      model::frameJacobian(m, d, f, J);
      EXPECT_LT(relErr(J, ref.frameJacobian(name)), kTol) << name;
      EXPECT_LT(relErr(model::frameBiasAcceleration(m, d, f), ref.frameBiasAcceleration(name)), kTol) << name;
      ++c.frames;
    }
    model::massMatrix(m, d, dyn, M);
    EXPECT_LT(relErr(M, ref.massMatrix()), kDynamicsTol);
    model::biasForces(m, d, dyn, nu, model::kStandardGravity, h);
    EXPECT_LT(relErr(h, ref.biasForces(model::kStandardGravity)), kDynamicsTol);
    ++c.configurations;
  }
  return c;
}

std::vector<std::string> allFrames(const std::filesystem::path& urdf, const model::ModelOptions& options) {
  const RobotModel m = RobotModel::fromUrdfFile(urdf, options);
  std::vector<std::string> names;
  for (const auto& f : m.frames()) names.push_back(f.name);
  return names;
}

TEST(SimbodyCrossCheck, ShippedIcub) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto frames = allFrames(robot.urdf_path, robot.options);
  const Compared c = compareWithSimbody(robot.urdf_path, robot.options, frames, 1, 50);
  EXPECT_EQ(c.configurations, 50);
  EXPECT_GE(c.frames, 50 * 41);
}

TEST(SimbodyCrossCheck, RealisticVariantWithOtherRootConvention) {
  // Same robot, described like a real one: root x backward / y right, many fixed frames.
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const std::filesystem::path variant = TELEWALK_REALISTIC_URDF;
  const RobotModel m = RobotModel::fromUrdfFile(variant, robot.options);
  EXPECT_GT(m.nUrdfLinks(), 150);
  EXPECT_EQ(m.nJoints(), robot.model.nJoints());
  EXPECT_EQ(m.nBodies(), robot.model.nBodies());  // fixed joints merged away
  EXPECT_NEAR(m.totalMass(), robot.model.totalMass(), 1e-9);
  const auto frames = allFrames(variant, robot.options);
  const Compared c = compareWithSimbody(variant, robot.options, frames, 2, 20);
  EXPECT_EQ(c.configurations, 20);

  // Physically the same robot: relative poses of the controller's frames agree with the shipped URDF.
  model::RobotData a(robot.model), b(m);
  model::forwardKinematics(robot.model, a, Eigen::Isometry3d::Identity(), robot.home_posture);
  model::forwardKinematics(m, b, Eigen::Isometry3d::Identity(), robot.home_posture);
  const auto rel = [](const RobotModel& mm, const model::RobotData& dd, const char* x, const char* y) {
    return (model::framePose(mm, dd, mm.frameIndex(x)).inverse() * model::framePose(mm, dd, mm.frameIndex(y))).matrix();
  };
  for (const char* f : {"r_sole", "l_hand", "r_hand", "head", "chest"})
    EXPECT_LT((rel(robot.model, a, "l_sole", f) - rel(m, b, "l_sole", f)).norm(), 1e-9) << f;
  const Eigen::Vector3d ca = model::framePose(robot.model, a, robot.model.frameIndex("l_sole")).inverse() * model::centerOfMass(a);
  const Eigen::Vector3d cb = model::framePose(m, b, m.frameIndex("l_sole")).inverse() * model::centerOfMass(b);
  EXPECT_LT((ca - cb).norm(), 1e-9);
}

TEST(SimbodyCrossCheck, RandomTreesWithPrismaticAndLockedJoints) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto urdf = testing::makeRandomUrdf(seed, 18);
    const auto path = std::filesystem::temp_directory_path() / ("telewalk_random_" + std::to_string(seed) + ".urdf");
    std::ofstream(path) << urdf.xml;
    model::ModelOptions opt;
    for (std::size_t i = 0; i < urdf.movable_joints.size(); ++i) {
      if (i % 3 == 2)
        opt.locked_joint_positions[urdf.movable_joints[i]] = 0.3 * static_cast<double>(i % 5) - 0.5;
      else
        opt.controlled_joints.push_back(urdf.movable_joints[i]);
    }
    compareWithSimbody(path, opt, urdf.links, 10 + seed, 10);
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace telewalk
