// The Simbody plant holds the iCub standing in its home posture: no fall, the contact forces carry
// the weight, the measurements are consistent, and bad references are rejected.
#include <gtest/gtest.h>

#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/simbody_plant.hpp"

namespace telewalk::sim {
namespace {

struct Standing {
  model::RobotDescription robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  Eigen::Isometry3d X_WB;
  Standing() {
    model::RobotData d(robot.model);
    // Left sole flat on the ground (z = 0); the home posture puts the right sole level with it.
    X_WB = model::basePoseFromFrame(robot.model, d, robot.home_posture, robot.frames.left_sole,
                                    Eigen::Isometry3d::Identity());
  }
};

TEST(SimbodyPlant, StandsInHomePosture) {
  Standing st;
  SimbodyPlantOptions opt;
  SimbodyPlant plant(st.robot, opt);
  plant.reset(st.X_WB, st.robot.home_posture);
  io::RobotMeasurement m;
  m.joint_positions.resize(plant.nJoints());
  m.joint_velocities.resize(plant.nJoints());
  for (int k = 0; k < 200; ++k) plant.waitForNextCycle();  // 2 s
  ASSERT_FALSE(plant.fallState().fallen) << plant.fallState().reason;
  ASSERT_TRUE(plant.read(m));
  EXPECT_NEAR(m.time_s, 2.0, 1e-9);
  const double weight = st.robot.model.totalMass() * opt.gravity_mps2;
  const double fz = m.left_foot_wrench[2] + m.right_foot_wrench[2];
  EXPECT_NEAR(fz, weight, 0.02 * weight);
  EXPECT_GT(m.left_foot_wrench[2], 0.3 * weight);
  EXPECT_GT(m.right_foot_wrench[2], 0.3 * weight);
  EXPECT_LT(m.joint_velocities.cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((m.joint_positions - st.robot.home_posture).cwiseAbs().maxCoeff(), 0.1);
  // The base settles by the contact compression only.
  EXPECT_NEAR(plant.trueBasePose().translation().z(), st.X_WB.translation().z(), 0.01);
  EXPECT_LT((plant.trueBasePose().translation().head<2>() - st.X_WB.translation().head<2>()).norm(), 0.01);
  RecordProperty("real_time_factor", std::to_string(plant.integrationWallSeconds() / 2.0));
  std::printf("standing: %.3f wall s per simulated s, %d contact points\n", plant.integrationWallSeconds() / 2.0,
              plant.nContactPoints());
}

TEST(SimbodyPlant, RejectsBadReferences) {
  Standing st;
  SimbodyPlant plant(st.robot, {});
  plant.reset(st.X_WB, st.robot.home_posture);
  Eigen::VectorXd q = st.robot.home_posture;
  q[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(plant.writePositionReferences(q));
  EXPECT_FALSE(plant.writePositionReferences(Eigen::VectorXd::Zero(3)));
  EXPECT_TRUE(plant.writePositionReferences(st.robot.home_posture));
}

TEST(SimbodyPlant, FallsWhenServosLetGo) {
  // With very weak servos the robot collapses, and the plant says so.
  Standing st;
  SimbodyPlantOptions opt;
  opt.servo_default_stiffness = 0.005;  // kp about 1 N m/rad
  for (auto& g : st.robot.groups) g.servo_kp = g.servo_kd = -1;  // every joint on the default
  SimbodyPlant plant(st.robot, opt);
  plant.reset(st.X_WB, st.robot.home_posture);
  for (int k = 0; k < 300 && !plant.fallState().fallen; ++k) plant.waitForNextCycle();
  EXPECT_TRUE(plant.fallState().fallen);
  EXPECT_FALSE(plant.fallState().reason.empty());
}

}  // namespace
}  // namespace telewalk::sim
