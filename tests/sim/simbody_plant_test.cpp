// The Simbody plant holds the iCub standing in its home posture: no fall, the contact forces carry
// the weight, the measurements are consistent, and bad references are rejected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/simbody_plant.hpp"

namespace telewalk::sim {
namespace {

struct Standing {
  model::RobotDescription robot;
  Eigen::Isometry3d X_WB;
  explicit Standing(const std::filesystem::path& toml = TELEWALK_SOURCE_DIR "/models/icub/robot.toml")
      : robot(model::RobotDescription::load(toml)) {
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

// Stands 2 s; the feet carry the weight, and both feet touch at the corners of their sole rectangles.
void expectStands(Standing& st) {
  SimbodyPlant plant(st.robot, {});
  EXPECT_EQ(plant.nContactPoints(), 8);
  plant.reset(st.X_WB, st.robot.home_posture);
  io::RobotMeasurement m;
  m.joint_positions.resize(plant.nJoints());
  m.joint_velocities.resize(plant.nJoints());
  for (int k = 0; k < 200; ++k) plant.waitForNextCycle();
  ASSERT_FALSE(plant.fallState().fallen) << plant.fallState().reason;
  ASSERT_TRUE(plant.read(m));
  const double weight = st.robot.model.totalMass() * 9.81;
  EXPECT_NEAR(m.left_foot_wrench[2] + m.right_foot_wrench[2], weight, 0.02 * weight);
  EXPECT_GT(m.left_foot_wrench[2], 0.3 * weight);
  EXPECT_GT(m.right_foot_wrench[2], 0.3 * weight);
  // The contact plane is z = rect.z in the sole frame: the base settles by that and the compression.
  EXPECT_NEAR(plant.trueBasePose().translation().z(), st.X_WB.translation().z() - st.robot.contact.sole[0].z, 0.01);
}

TEST(SimbodyPlant, MeshOnlyRobotStandsOnItsDeclaredSoles) {
  // The realistic variant has no collision primitive: the [contact] rectangles are all it stands on.
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  std::string t(std::istreambuf_iterator<char>(in), {});
  t.replace(t.find("urdf = \"icub.urdf\""), 18, "urdf = \"" TELEWALK_REALISTIC_URDF "\"");
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_plant_realistic_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  Standing st(path);
  ASSERT_EQ(st.robot.model.collisionShapes().size(), 0u);
  expectStands(st);
  std::filesystem::remove(path);
}

TEST(SimbodyPlant, ErgoCubStandsOnItsFootBoxes) {
  Standing st(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  expectStands(st);
}

TEST(SimbodyPlant, ServoGainsFromGroupsElseScaledByTheRobot) {
  Standing st;
  const int knee = st.robot.model.jointIndex("l_knee"), elbow = st.robot.model.jointIndex("r_elbow");
  st.robot.groups[st.robot.joint_group[elbow]].servo_kp = -1;  // this group now sets no gains
  SimbodyPlantOptions opt;
  opt.servo_default_stiffness = 3.0;
  opt.servo_default_damping_s = 0.02;
  SimbodyPlant plant(st.robot, opt);
  EXPECT_DOUBLE_EQ(plant.servoKp()[knee], 1500.0);
  EXPECT_DOUBLE_EQ(plant.servoKd()[knee], 15.0);
  const double mgh = st.robot.model.totalMass() * opt.gravity_mps2 * st.robot.derived.com_height_m;
  EXPECT_NEAR(plant.servoKp()[elbow], 3.0 * mgh, 1e-9);
  EXPECT_NEAR(plant.servoKd()[elbow], 0.02 * 3.0 * mgh, 1e-9);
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
