// Issue 25: the MuJoCo robot against the Simbody plant on the same robot description (mass, CoM and the
// feet's normal forces standing; joint trajectories of a scripted motion in free fall), its torque mode,
// its refusal of a URDF that MuJoCo cannot compile, and a control loop that allocates nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/alloc_counter.hpp"
#include "icub_on_the_ground.hpp"
#include "io/config.hpp"
#include "model/kinematics.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/engine.hpp"
#include "sim/mujoco/mujoco_robot.hpp"
#include "sim/simbody_plant.hpp"

namespace telewalk::sim {
namespace {

using testing::IcubOnTheGround;

io::RobotMeasurement sized(int n) {
  io::RobotMeasurement m;
  m.joint_positions.resize(n);
  m.joint_velocities.resize(n);
  m.true_joint_positions.resize(n);
  return m;
}

// Both engines, ideal profile, standing 1 s in the home posture: the same robot to within 1 %.
// Both robots: the iCub and the ergoCub (placeholder limits capped, another mass distribution).
class StandingCrossCheck : public ::testing::TestWithParam<const char*> {};

TEST_P(StandingCrossCheck, AgreesWithSimbodyOnMassComAndFootForces) {
  struct Robot {
    model::RobotDescription robot;
    Eigen::Isometry3d X_WB;
  };
  Robot st{model::RobotDescription::load(std::string(TELEWALK_SOURCE_DIR "/models/") + GetParam() + "/robot.toml"), {}};
  {
    model::RobotData d(st.robot.model);
    st.X_WB = model::basePoseFromFrame(st.robot.model, d, st.robot.home_posture, st.robot.frames.left_sole,
                                       Eigen::Isometry3d::Identity());
  }
  SimbodyPlant simbody(st.robot, {});
  MujocoRobot mujoco(st.robot, {}, {});
  simbody.reset(st.X_WB, st.robot.home_posture);
  mujoco.reset(st.X_WB, st.robot.home_posture);
  for (int k = 0; k < 100; ++k) {
    simbody.waitForNextCycle();
    mujoco.waitForNextCycle();
  }
  ASSERT_FALSE(simbody.hasFallen()) << simbody.fallState().reason;
  ASSERT_FALSE(mujoco.hasFallen()) << mujoco.fallState().reason;
  EXPECT_NEAR(mujoco.plantMass(), simbody.plantMass(), 0.01 * simbody.plantMass());
  EXPECT_NEAR(mujoco.report().mass_kg, st.robot.model.totalMass(), 1e-9 * st.robot.model.totalMass());
  // Simbody's CoM: the project's model (the one Simbody is built from) at Simbody's true state.
  io::RobotMeasurement ms = sized(simbody.nJoints()), mm = sized(mujoco.nJoints());
  simbody.read(ms);
  mujoco.read(mm);
  model::RobotData data(st.robot.model);
  model::forwardKinematics(st.robot.model, data, simbody.trueBasePose(), ms.true_joint_positions);
  const Eigen::Vector3d com_simbody = model::centerOfMass(data);
  const Eigen::Vector3d com_mujoco = mujoco.trueComPosition();
  // 1 % of the CoM height, per axis (the horizontal coordinates are near 0: relative to them means nothing).
  const double tol = 0.01 * com_simbody.z();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(com_mujoco[k], com_simbody[k], tol) << "axis " << k;
  const double weight = simbody.plantMass() * 9.81;
  for (const io::RobotMeasurement* m : {&ms, &mm}) {
    EXPECT_NEAR(m->left_foot_wrench[2] + m->right_foot_wrench[2], weight, 0.01 * weight);
  }
  EXPECT_NEAR(mm.left_foot_wrench[2], ms.left_foot_wrench[2], 0.01 * weight);
  EXPECT_NEAR(mm.right_foot_wrench[2], ms.right_foot_wrench[2], 0.01 * weight);
  std::printf("%s standing 1 s: mass %.4f / %.4f kg; CoM mujoco (%.4f %.4f %.4f) simbody (%.4f %.4f %.4f); Fz L %.2f / %.2f "
              "R %.2f / %.2f N (mujoco / simbody)\n",
              GetParam(), mujoco.plantMass(), simbody.plantMass(), com_mujoco.x(), com_mujoco.y(), com_mujoco.z(), com_simbody.x(),
              com_simbody.y(), com_simbody.z(), mm.left_foot_wrench[2], ms.left_foot_wrench[2], mm.right_foot_wrench[2],
              ms.right_foot_wrench[2]);
}
INSTANTIATE_TEST_SUITE_P(MujocoRobot, StandingCrossCheck, ::testing::Values("icub", "ergocub"));

// Without contact (the robot in free fall 3 m above the floor), the same servo references give the same
// joint trajectories on both engines: the same PD law on the same inertias, only the integrators differ.
TEST(MujocoRobot, ScriptedMotionInFreeFallFollowsSimbody) {
  IcubOnTheGround st;
  Eigen::Isometry3d X_WB = st.X_WB;
  X_WB.translation().z() += 3.0;
  SimbodyPlantOptions so;
  so.accuracy = 1e-5;  // the reference: tight error control
  SimbodyPlant simbody(st.robot, so);
  // MuJoCo's semi-implicit Euler is first order: the difference shrinks with its step (measured
  // 2026-12-21: 1.9e-3 rad at 1 ms, 3.8e-4 at 0.2 ms, 2.1e-4 at 0.1 ms, the rest Simbody's own error).
  MujocoOptions mo;
  mo.timestep_s = 2e-4;
  MujocoRobot mujoco(st.robot, so, mo);
  simbody.reset(X_WB, st.robot.home_posture);
  mujoco.reset(X_WB, st.robot.home_posture);
  const int n = st.robot.model.nJoints();
  io::RobotMeasurement ms = sized(n), mm = sized(n);
  Eigen::VectorXd q_ref(n);
  double worst_rad = 0, largest_motion_rad = 0;
  for (int k = 0; k < 50; ++k) {  // 0.5 s: 1.2 m of fall
    const double t = 0.01 * k;
    for (int j = 0; j < n; ++j) q_ref[j] = st.robot.home_posture[j] + 0.2 * std::sin(2 * 3.14159265 * (1.0 + 0.1 * j) * t);
    simbody.writePositionReferences(q_ref);
    mujoco.writePositionReferences(q_ref);
    simbody.waitForNextCycle();
    mujoco.waitForNextCycle();
    simbody.read(ms);
    mujoco.read(mm);
    worst_rad = std::max(worst_rad, (ms.true_joint_positions - mm.true_joint_positions).cwiseAbs().maxCoeff());
    largest_motion_rad = std::max(largest_motion_rad, (ms.true_joint_positions - st.robot.home_posture).cwiseAbs().maxCoeff());
  }
  ASSERT_LT(mm.left_foot_wrench.norm() + ms.left_foot_wrench.norm(), 1e-9);  // no contact at all
  // Free fall: whatever the joints do, the centre of mass falls at g (momentum is conserved sideways).
  // Measured: 2.5e-4 m/s off (MuJoCo), 2.9e-4 (Simbody), the integrators' errors, of -4.9 m/s.
  const Eigen::Vector3d v_com(0, 0, -9.81 * mujoco.time());
  EXPECT_LT((mujoco.trueComVelocity() - v_com).norm(), 1e-3) << mujoco.trueComVelocity().transpose();
  EXPECT_LT((simbody.trueComVelocity() - v_com).norm(), 1e-3) << simbody.trueComVelocity().transpose();
  // Measured 2026-12-21 (2fcebd7 + this change): 3.8e-4 rad at most over 0.5 s, joints moving up to
  // 0.22 rad. Bound: 1e-3 rad (a servo law, gain or inertia that differs shows up as 1e-2 and more).
  EXPECT_GT(largest_motion_rad, 0.1);
  EXPECT_LT(worst_rad, 1e-3);
  std::printf("free fall: worst joint difference %.3g rad (motion up to %.3g rad)\n", worst_rad, largest_motion_rad);
}

TEST(MujocoRobot, TorqueCommandWithStiffnessHoldsThePostureAndBadCommandsAreRefused) {
  IcubOnTheGround st;
  MujocoRobot robot(st.robot, {}, {});
  ASSERT_TRUE(robot.supportsTorqueCommands());
  robot.reset(st.X_WB, st.robot.home_posture);
  const int n = robot.nJoints();
  io::JointTorqueCommand c;
  c.resize(n);
  c.position = st.robot.home_posture;
  c.stiffness = robot.servoKp();
  c.damping = robot.servoKd();
  ASSERT_TRUE(robot.writeTorqueCommand(c));
  for (int k = 0; k < 200; ++k) robot.waitForNextCycle();  // 2 s
  ASSERT_FALSE(robot.hasFallen()) << robot.fallState().reason;
  io::RobotMeasurement m = sized(n);
  robot.read(m);
  EXPECT_LT((m.true_joint_positions - st.robot.home_posture).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_NEAR(robot.trueBasePose().translation().z(), st.X_WB.translation().z(), 0.01);
  // Zero stiffness and damping, zero torque: the robot collapses (the command is really what acts).
  c.stiffness.setZero();
  c.damping.setZero();
  ASSERT_TRUE(robot.writeTorqueCommand(c));
  for (int k = 0; k < 200 && !robot.hasFallen(); ++k) robot.waitForNextCycle();
  EXPECT_TRUE(robot.hasFallen());
  // Refused: NaN, a wrong size, a negative gain; the command in force stays.
  io::JointTorqueCommand bad = c;
  bad.feedforward_torque[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(robot.writeTorqueCommand(bad));
  bad = c;
  bad.position.resize(n - 1);
  EXPECT_FALSE(robot.writeTorqueCommand(bad));
  bad = c;
  bad.stiffness[0] = -1;
  EXPECT_FALSE(robot.writeTorqueCommand(bad));
  bad = c;
  bad.damping[n - 1] = -0.1;
  EXPECT_FALSE(robot.writeTorqueCommand(bad));
}

TEST(MujocoRobot, TorqueLagFollowsTheGroupBandwidth) {
  IcubOnTheGround st;
  for (model::JointGroup& g : st.robot.groups) g.torque_bandwidth_hz = 10;  // tau = 1 / (2 pi 10) = 15.9 ms
  MujocoOptions o;
  MujocoRobot robot(st.robot, {}, o);
  Eigen::Isometry3d X_WB = st.X_WB;
  X_WB.translation().z() += 3.0;  // in the air: the torque acts on the joint alone
  robot.reset(X_WB, st.robot.home_posture);
  io::JointTorqueCommand c;
  c.resize(robot.nJoints());
  c.feedforward_torque.setConstant(1.0);
  ASSERT_TRUE(robot.writeTorqueCommand(c));  // from 0 (no servo torque at rest): a unit step
  robot.integrateWithinPeriod(robot.cycleStartTime() + 0.005);
  // After k steps of h: 1 - exp(-2 pi f k h) (the lag's exact discretisation; the last applied step is k).
  const double expected = 1 - std::exp(-2 * 3.14159265358979 * 10 * 0.005);
  EXPECT_NEAR(robot.appliedJointTorques()[0], expected, 1e-9);
}

// Time-true runs (exact_reference_times): the robot lands on a reference's arrival time with a shorter
// step, and on the period boundary; otherwise it moves in whole physics steps.
TEST(MujocoRobot, IntegrationWithinAPeriodLandsOnTheReferenceTime) {
  IcubOnTheGround st;
  for (const bool exact : {true, false}) {
    SimbodyPlantOptions so;
    so.exact_reference_times = exact;
    MujocoRobot robot(st.robot, so, {});
    robot.reset(st.X_WB, st.robot.home_posture);
    robot.waitForNextCycle();
    robot.integrateWithinPeriod(0.01 + 0.0043);
    EXPECT_NEAR(robot.time(), exact ? 0.0143 : 0.014, 1e-12);
    EXPECT_EQ(robot.steps(), exact ? 15 : 14);
    robot.waitForNextCycle();
    EXPECT_NEAR(robot.time(), 0.02, 1e-12);
    EXPECT_NEAR(robot.cycleStartTime(), 0.02, 1e-12);
    EXPECT_EQ(robot.steps(), exact ? 21 : 20);
  }
}

// Behind the time-true robot a torque command is held like references and reaches the joints when the
// computation ends (here 4.3 ms into the period); a robot without torque control still refuses it.
TEST(MujocoRobot, TimeTrueRobotPassesTorqueCommandsAtTheirArrival) {
  IcubOnTheGround st;
  SimbodyPlantOptions so;
  so.exact_reference_times = true;
  MujocoRobot robot(st.robot, so, {});
  Eigen::Isometry3d X_WB = st.X_WB;
  X_WB.translation().z() += 3.0;  // in the air: the torque acts on the joints alone
  robot.reset(X_WB, st.robot.home_posture);
  CycleTimingOptions timing;
  timing.mode = TimingMode::Profile;
  timing.constant_cycle_time_s = 0.0043;
  TimeTrueRobot time_true(robot, timing, nullptr, 10);
  ASSERT_TRUE(time_true.supportsTorqueCommands());
  io::RobotMeasurement m = sized(robot.nJoints());
  io::JointTorqueCommand c;
  c.resize(robot.nJoints());
  c.feedforward_torque.setConstant(2.0);
  time_true.read(m);
  ASSERT_TRUE(time_true.writeTorqueCommand(c));
  io::JointTorqueCommand bad = c;
  bad.damping[0] = -1;
  EXPECT_FALSE(time_true.writeTorqueCommand(bad));
  time_true.waitForNextCycle();
  // The command arrived at 4.3 ms: 4 steps and a 0.3 ms one before it, a 0.7 ms one and 5 after it.
  EXPECT_EQ(robot.steps(), 11);
  ASSERT_EQ(time_true.measurementToReferenceDelays().size(), 1u);
  EXPECT_NEAR(time_true.measurementToReferenceDelays()[0], 0.0043, 1e-12);
  // Instant torque loop: the last step's torque is the command's.
  EXPECT_NEAR(robot.appliedJointTorques()[0], 2.0, 1e-12);
  // The Simbody plant takes torque commands too (issue 24): the time-true robot passes its answer on.
  SimbodyPlant simbody(st.robot, {});
  TimeTrueRobot on_simbody(simbody, timing, nullptr, 10);
  EXPECT_TRUE(on_simbody.supportsTorqueCommands());
  EXPECT_TRUE(on_simbody.writeTorqueCommand(c));
  EXPECT_FALSE(on_simbody.writeTorqueCommand(bad));
}

TEST(MujocoRobot, UrdfMujocoCannotCompileIsAConfigErrorWithItsMessageAtTheRobotKey) {
  // A moving leaf link without mass (the head): the project's model accepts it (the Simbody plant gives it a token mass),
  // MuJoCo refuses it.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("telewalk_mujoco_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf");
  std::string urdf(std::istreambuf_iterator<char>(in), {});
  const std::size_t link = urdf.find("<link name=\"head_link\">");
  ASSERT_NE(link, std::string::npos);
  const std::size_t a = urdf.find("<inertial>", link), b = urdf.find("</inertial>", link);
  urdf.erase(a, b + 11 - a);
  std::ofstream(dir / "icub.urdf") << urdf;
  std::filesystem::copy_file(TELEWALK_SOURCE_DIR "/models/icub/robot.toml", dir / "robot.toml");
  const model::RobotDescription robot = model::RobotDescription::load(dir / "robot.toml");
  try {
    MujocoRobot r(robot, {}, {});
    ADD_FAILURE() << "MuJoCo compiled a massless moving body";
  } catch (const io::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("robot.toml"), std::string::npos) << what;
    EXPECT_EQ(e.key(), "robot.urdf") << what;
    EXPECT_GT(e.line(), 0) << what;
    EXPECT_NE(what.find("mass and inertia of moving bodies"), std::string::npos) << what;  // MuJoCo's words
    std::printf("refused: %s\n", what.c_str());
  }
  std::filesystem::remove_all(dir);
}

TEST(MujocoRobot, EngineOptionsAreValidatedWithFileLineAndKey) {
  const auto refused = [](const std::string& text, const std::string& key) {
    const io::ConfigFile f = io::ConfigFile::parse(text, "walk.toml");
    try {
      (void)EngineOptions::fromConfig(f.root().table("sim"), 0.01);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
      EXPECT_EQ(e.file(), "walk.toml");
    }
  };
  refused("[sim]\nengine = \"bullet\"\n", "sim.engine");
  refused("[sim]\n[sim.mujoco]\ntimestep_s = 0.003\n", "sim.mujoco.timestep_s");
  refused("[sim]\n[sim.mujoco]\ncone = \"round\"\n", "sim.mujoco.cone");
  refused("[sim]\n[sim.mujoco]\nsolref = [0.001, 1.0]\n", "sim.mujoco.solref");
  refused("[sim]\n[sim.mujoco]\nsolimp = [0.99, 0.9, 0.001]\n", "sim.mujoco.solimp");
  refused("[sim]\n[sim.mujoco]\nstep = 0.001\n", "sim.mujoco.step");
  {  // MuJoCo's default 1 ms step and a 2.5 ms period: refused at the engine key, and by the robot itself.
    const io::ConfigFile f = io::ConfigFile::parse("[sim]\nengine = \"mujoco\"\n", "walk.toml");
    EXPECT_THROW((void)EngineOptions::fromConfig(f.root().table("sim"), 0.0025), io::ConfigError);
    IcubOnTheGround st;
    SimbodyPlantOptions so;
    so.period_s = 0.0025;
    EXPECT_THROW(MujocoRobot(st.robot, so, {}), io::ConfigError);
  }
  const io::ConfigFile ok = io::ConfigFile::parse(
      "[sim]\nengine = \"mujoco\"\n[sim.mujoco]\ntimestep_s = 0.0005\ncone = \"elliptic\"\nsolref = [0.01, 1.0]\n", "walk.toml");
  const EngineOptions o = EngineOptions::fromConfig(ok.root().table("sim"), 0.01);
  EXPECT_EQ(o.engine, Engine::Mujoco);
  EXPECT_EQ(o.mujoco.cone, "elliptic");
  EXPECT_DOUBLE_EQ(o.mujoco.timestep_s, 0.0005);
  EXPECT_DOUBLE_EQ(o.mujoco.solref_timeconst_s, 0.01);
}

TEST(MujocoRobot, TerrainItCannotRepresentIsRefused) {
  IcubOnTheGround st;
  PlantSetup setup;
  setup.terrain.slope_deg = 5;
  setup.terrain.step_height_m = 0.01;
  EXPECT_THROW(MujocoRobot(st.robot, {}, {}, setup), io::ConfigError);
  // A contact table it cannot represent: corner spheres wider than the sole (at the robot TOML's key).
  MujocoOptions wide;
  wide.sole_sphere_radius_m = 0.05;  // 10 cm across, the iCub's sole is 9.8 cm wide
  try {
    MujocoRobot r(st.robot, {}, wide);
    ADD_FAILURE() << "accepted spheres wider than the sole";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "contact.left_sole_x") << e.what();
    EXPECT_GT(e.line(), 0) << e.what();
  }
}

// Soft ground: the sinkage of Simbody's spring per contact point, on MuJoCo's soft constraint.
TEST(MujocoRobot, SoftGroundSinksAsSimbodysSpringsDo) {
  IcubOnTheGround st;
  PlantSetup setup;
  setup.profile.name = "ideal";
  setup.terrain.stiffness_npm = 2e4;
  setup.terrain.damping_nspm = 500;
  double sink[2][2];  // [engine][soft]
  for (int soft = 0; soft < 2; ++soft) {
    const PlantSetup s = soft ? setup : PlantSetup{};
    SimbodyPlant simbody(st.robot, {}, s);
    MujocoRobot mujoco(st.robot, {}, {}, s);
    SimulatedRobot* robots[2] = {&simbody, &mujoco};
    for (int e = 0; e < 2; ++e) {
      robots[e]->reset(st.X_WB, st.robot.home_posture);
      for (int k = 0; k < 200; ++k) robots[e]->waitForNextCycle();
      ASSERT_FALSE(robots[e]->hasFallen()) << robots[e]->fallState().reason;
      sink[e][soft] = st.X_WB.translation().z() - robots[e]->trueBasePose().translation().z();
    }
  }
  const double simbody_more = sink[0][1] - sink[0][0], mujoco_more = sink[1][1] - sink[1][0];
  std::printf("soft ground 2e4 N/m: simbody sinks %.4f m more than on its rigid ground, mujoco %.4f m more\n",
              simbody_more, mujoco_more);
  // Measured 2026-12-21: Simbody 2.1 mm, MuJoCo 2.6 mm (MuJoCo's regulariser approximates the contact's
  // effective mass). Bound: 30 %, the Simbody plant's own test's margin on its contact law.
  EXPECT_NEAR(mujoco_more, simbody_more, 0.3 * simbody_more);
}

// The ground boxes' top faces are TerrainOptions::height: a 2 cm step and a 10 deg slope, probed by the
// robot standing on them (its sole heights after settling) and by MuJoCo's ray casts.
TEST(MujocoRobot, SlopeAndStepBoxesAreTheTerrainsHeight) {
  IcubOnTheGround st;
  for (int variant = 0; variant < 3; ++variant) {
    PlantSetup setup;
    if (variant == 0) {
      setup.terrain.step_height_m = 0.02;
      setup.terrain.step_distance_m = -0.5;  // the robot stands on the raised part
      setup.terrain.step_direction_deg = 0;
    } else if (variant == 1) {
      setup.terrain.step_height_m = -0.03;
      setup.terrain.step_distance_m = -0.4;
      setup.terrain.step_direction_deg = 90;
    } else {
      setup.terrain.slope_deg = 10;
      setup.terrain.slope_start_m = 0.5;
      setup.terrain.slope_direction_deg = 30;
    }
    MujocoRobot robot(st.robot, {}, {}, setup);
    for (const auto& [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.3}, {-0.7, 0.2}, {2.0, 1.5}, {0.3, -0.9}}) {
      const double h = setup.terrain.height(x, y);
      EXPECT_NEAR(robot.groundHeightByRay(x, y), h, 1e-9) << "variant " << variant << " at " << x << ", " << y;
    }
    Eigen::Isometry3d X_WB = st.X_WB;
    X_WB.translation().z() += setup.terrain.height(0, 0);
    robot.reset(X_WB, st.robot.home_posture);
    for (int k = 0; k < 50; ++k) robot.waitForNextCycle();
    EXPECT_FALSE(robot.hasFallen()) << robot.fallState().reason;
    EXPECT_NEAR(robot.trueBasePose().translation().z(), X_WB.translation().z(), 0.01) << "variant " << variant;
  }
}

TEST(MujocoRobot, TheLoopAllocatesNothing) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  IcubOnTheGround st;
  PlantSetup setup;
  setup.profile.latency_cycles = 1;
  setup.profile.encoders.position_noise_rad = 1e-4;
  setup.profile.imu.gyro_noise_radps = 1e-3;
  setup.profile.joint_friction = setup.profile.reflected_inertia = true;
  SimbodyPlantOptions so;
  so.exact_reference_times = true;  // the time-true path: shorter steps to land on a reference's time
  MujocoRobot robot(st.robot, so, {}, setup);
  robot.reset(st.X_WB, st.robot.home_posture);
  io::RobotMeasurement m = sized(robot.nJoints());
  io::JointTorqueCommand c;
  c.resize(robot.nJoints());
  c.position = st.robot.home_posture;
  c.stiffness = robot.servoKp();
  robot.read(m);
  const Eigen::VectorXd q = st.robot.home_posture;
  telewalk::testing::AllocationCounter count;
  for (int k = 0; k < 50; ++k) {
    robot.read(m);
    if (k % 2) robot.writePositionReferences(q);
    else robot.writeTorqueCommand(c);
    robot.integrateWithinPeriod(robot.cycleStartTime() + 0.004);
    robot.waitForNextCycle();
  }
  EXPECT_EQ(count.count(), 0u);
  // Behind the time-true robot, as ControlSession runs it (measured computation times).
  CycleTimingOptions timing;
  timing.mode = TimingMode::Measured;
  TimeTrueRobot time_true(robot, timing, nullptr, 100);
  telewalk::testing::AllocationCounter count_time_true;
  for (int k = 0; k < 50; ++k) {
    time_true.read(m);
    if (k % 2) time_true.writePositionReferences(q);
    else time_true.writeTorqueCommand(c);
    time_true.waitForNextCycle();
  }
  EXPECT_EQ(count_time_true.count(), 0u);
}

}  // namespace
}  // namespace telewalk::sim
