// The walk configs hold no robot numbers: loading one with a robot description takes the CoM height,
// the sole rectangles, the ZMP boxes and the nominal ZMP from the robot; an override of the CoM
// height more than 5 % off is reported; optional chains switch their tasks off.
#include <gtest/gtest.h>

#include <cmath>

#include "control/walking_controller.hpp"
#include "io/config.hpp"
#include "solvers/registry.hpp"

namespace telewalk::control {
namespace {

const char* kWalk = TELEWALK_SOURCE_DIR "/config/walk.toml";

TEST(RobotGeometry, IcubValuesComeFromItsDescription) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  const auto cfg = io::ConfigFile::load(kWalk);
  const WalkingControllerOptions o = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  const auto& t = o.layers.trajectory;
  EXPECT_DOUBLE_EQ(t.dcm.com_height, robot.derived.com_height_m);
  EXPECT_DOUBLE_EQ(t.feet.sole.left.x_max, 0.131);
  EXPECT_DOUBLE_EQ(t.feet.sole.right.y_min, -0.053);
  EXPECT_DOUBLE_EQ(t.feet.zmp_box.left.x_min, -0.02);   // declared in [contact]
  EXPECT_DOUBLE_EQ(t.feet.zmp_box.right.y_min, -0.05);
  EXPECT_DOUBLE_EQ(t.dcm.zmp_offset.x(), 0.015);
  EXPECT_TRUE(t.warnings.empty());
}

TEST(RobotGeometry, ErgoCubZmpBoxesAreItsSolesScaled) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  const auto cfg = io::ConfigFile::load(kWalk);
  const WalkingControllerOptions o = WalkingControllerOptions::fromConfig(cfg.root(), robot);
  const auto& f = o.layers.trajectory.feet;
  EXPECT_DOUBLE_EQ(o.layers.trajectory.dcm.com_height, robot.derived.com_height_m);
  EXPECT_NEAR(o.layers.trajectory.dcm.com_height, 0.70, 0.03);
  for (const trajectory::SoleRect* r : {&f.zmp_box.left, &f.zmp_box.right}) {
    const trajectory::SoleRect& s = r == &f.zmp_box.left ? f.sole.left : f.sole.right;
    EXPECT_NEAR(r->x_max - r->x_min, f.zmp_box_ratio.x() * (s.x_max - s.x_min), 1e-12);
    EXPECT_NEAR(r->y_max - r->y_min, f.zmp_box_ratio.y() * (s.y_max - s.y_min), 1e-12);
    EXPECT_NEAR(r->x_min + r->x_max, s.x_min + s.x_max, 1e-12);  // same centre
  }
  EXPECT_NEAR(o.layers.trajectory.dcm.zmp_offset.x(), 0.5 * (f.sole.left.x_min + f.sole.left.x_max), 1e-12);
}

TEST(RobotGeometry, CoMHeightOverrideFarFromTheModelWarns) {
  const auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  for (const double h : {0.513, robot.derived.com_height_m * 1.03}) {
    const auto cfg = io::ConfigFile::parse("[dcm]\ncom_height = " + std::to_string(h) + "\n", "override.toml");
    const WalkingControllerOptions o = WalkingControllerOptions::fromConfig(cfg.root(), robot);
    EXPECT_NEAR(o.layers.trajectory.dcm.com_height, h, 1e-6);  // the config wins
    const bool far = std::abs(h - robot.derived.com_height_m) > 0.05 * robot.derived.com_height_m;
    ASSERT_EQ(o.layers.trajectory.warnings.size(), far ? 1u : 0u) << h;
    if (far) {
      EXPECT_NE(o.layers.trajectory.warnings[0].find("[dcm] com_height = 0.513 m overrides"), std::string::npos);
    }
  }
}

TEST(RobotGeometry, TasksFollowTheRobotsChains) {
  auto robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  {
    WholeBodyQp qp(robot, {}, qp::makeSolver("active-set"));
    EXPECT_TRUE(qp.handTasks());
    EXPECT_TRUE(qp.neckTask());
    EXPECT_TRUE(qp.torsoTask());
    EXPECT_DOUBLE_EQ(qp.postureWeights()[robot.model.jointIndex("l_elbow")], 0.15);
    EXPECT_DOUBLE_EQ(qp.postureGains()[robot.model.jointIndex("l_knee")], 1.0);
  }
  // No neck role and no hand frames: those tasks are off, the ungrouped neck gets the default weights.
  for (auto& r : robot.joint_role)
    if (r == model::JointRole::Neck) r = model::JointRole::Other;
  for (int j = 0; j < robot.model.nJoints(); ++j)
    if (robot.model.joint(j).name.rfind("neck", 0) == 0) robot.joint_group[j] = -1;
  robot.frames.left_hand = robot.frames.right_hand = -1;
  WholeBodyQpParams p;
  p.posture_weight = 0.7;
  WholeBodyQp qp(robot, p, qp::makeSolver("active-set"));
  EXPECT_FALSE(qp.handTasks());
  EXPECT_FALSE(qp.neckTask());
  EXPECT_TRUE(qp.torsoTask());
  EXPECT_DOUBLE_EQ(qp.postureWeights()[robot.model.jointIndex("neck_yaw")], 0.7);
}

}  // namespace
}  // namespace telewalk::control
