// The plant profile (issue 14): the plant's own perturbed model, the servo torques of the first
// integrator step, the sensor models (quantisation, noise, bias, IMU, latency), the terrain, the
// scheduled pushes and the TOML that selects them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/plant_profile.hpp"
#include "sim/simbody_plant.hpp"
#include "icub_on_the_ground.hpp"

namespace telewalk::sim {
namespace {

using Robot = testing::IcubOnTheGround;

io::RobotMeasurement sized(int n) {
  io::RobotMeasurement m;
  m.joint_positions.resize(n);
  m.joint_velocities.resize(n);
  return m;
}

std::string fmt(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3f, %.3f, %.3f)", v.x(), v.y(), v.z());
  return b;
}

PlantSetup realistic() {
  const io::ConfigFile f = io::ConfigFile::parse("[plant]\nprofile = \"realistic\"\n", "test.toml");
  return PlantSetup::fromConfig(f.root());
}

// The servo references are held outside the Simbody State. SemiExplicitEuler2 starts each step from
// the derivatives cached in its advanced state; once anything has realised that state to Acceleration
// after the last step (the IMU sample does), a reference written afterwards would leave the first step
// on the old servo torques. Error control then rejects that step and retries smaller, so the state stays
// accurate but steps are wasted. Measured here, one cycle after a 0.2 rad elbow reference step in
// zero gravity, max 2 ms steps: 7 rejected steps (53 attempted) with the cached torques, 3 (46) once
// writePositionReferences drops them; the 0.1 ms reference run agrees with the joint state either way.
TEST(SimbodyPlant, FirstStepUsesTheNewReferences) {
  Robot r;
  const int elbow = r.robot.model.jointIndex("l_elbow");
  double u[2], q[2];
  long rejected[2];
  for (int run = 0; run < 2; ++run) {
    SimbodyPlantOptions opt;
    opt.gravity_mps2 = 0;
    opt.max_step_s = run == 0 ? 2e-3 : 1e-4;
    opt.accuracy = run == 0 ? 1e-3 : 1e-6;
    SimbodyPlant plant(r.robot, opt);
    Eigen::Isometry3d X = r.X_WB;
    X.translation().z() += 1.0;  // in the air
    plant.reset(X, r.robot.home_posture);
    plant.waitForNextCycle();  // one cycle at rest: the integrator has cached derivatives
    Eigen::VectorXd ref = r.robot.home_posture;
    ref[elbow] += 0.2;
    ASSERT_TRUE(plant.writePositionReferences(ref));
    const long attempted = plant.integratorStepsAttempted(), taken = plant.integratorStepsTaken();
    plant.waitForNextCycle();
    rejected[run] = (plant.integratorStepsAttempted() - attempted) - (plant.integratorStepsTaken() - taken);
    io::RobotMeasurement m = sized(plant.nJoints());
    plant.read(m);
    u[run] = m.joint_velocities[elbow];
    q[run] = m.joint_positions[elbow] - r.robot.home_posture[elbow];
  }
  std::printf("elbow after one cycle: coarse q %.5f u %.4f (%ld rejected steps), fine q %.5f u %.4f\n", q[0], u[0],
              rejected[0], q[1], u[1]);
  ASSERT_GT(u[1], 0.5);  // the step does move the joint
  EXPECT_NEAR(u[0], u[1], 0.03 * std::abs(u[1]));
  EXPECT_NEAR(q[0], q[1], 0.03 * std::abs(q[1]));
  EXPECT_LE(rejected[0], 4);
}

TEST(PlantProfile, ModelMismatchIsSeededBoundedAndNotTheControllers) {
  Robot r;
  const double m_model = r.robot.model.totalMass();
  SimbodyPlant ideal(r.robot, {});
  ideal.reset(r.X_WB, r.robot.home_posture);
  EXPECT_NEAR(ideal.plantMass(), m_model, 1e-5);  // massless bodies get a 1e-6 kg token
  PlantSetup s = realistic();
  ASSERT_EQ(s.profile.name, "realistic");
  ASSERT_DOUBLE_EQ(s.profile.mismatch.mass_ratio, 0.10);
  SimbodyPlant a(r.robot, {}, s), b(r.robot, {}, s);
  a.reset(r.X_WB, r.robot.home_posture);
  b.reset(r.X_WB, r.robot.home_posture);
  EXPECT_EQ(a.plantMass(), b.plantMass());  // a seed names one plant
  EXPECT_GT(std::abs(a.plantMass() - m_model), 1e-3);
  EXPECT_LT(std::abs(a.plantMass() - m_model), 0.10 * m_model);
  s.profile.seed += 1;
  SimbodyPlant c(r.robot, {}, s);
  c.reset(r.X_WB, r.robot.home_posture);
  EXPECT_NE(c.plantMass(), a.plantMass());
  std::printf("model %.3f kg, plant seed 14 %.3f kg, seed 15 %.3f kg\n", m_model, a.plantMass(), c.plantMass());
}

TEST(PlantProfile, SensorsAreQuantisedNoisyBiasedDelayedAndDeterministic) {
  Robot r;
  const PlantSetup s = realistic();
  SimbodyPlant ideal(r.robot, {}), a(r.robot, {}, s), b(r.robot, {}, s);
  for (SimbodyPlant* p : {&ideal, &a, &b}) p->reset(r.X_WB, r.robot.home_posture);
  const int n = ideal.nJoints();
  for (int k = 0; k < 150; ++k)
    for (SimbodyPlant* p : {&ideal, &a, &b}) p->waitForNextCycle();
  io::RobotMeasurement mi = sized(n), ma = sized(n), mb = sized(n);
  ideal.read(mi);
  a.read(ma);
  b.read(mb);
  // Deterministic: the same seed gives the same readings.
  EXPECT_EQ(ma.joint_positions, mb.joint_positions);
  EXPECT_EQ(ma.left_foot_wrench, mb.left_foot_wrench);
  // One cycle of latency: the sample is a period old; the ideal plant's is current.
  EXPECT_NEAR(mi.time_s, 1.5, 1e-9);
  EXPECT_NEAR(ma.time_s, 1.49, 1e-9);
  // Encoders on the grid of their resolution.
  const double res = s.profile.encoders.resolution_rad;
  for (int j = 0; j < n; ++j) EXPECT_NEAR(std::remainder(ma.joint_positions[j], res), 0.0, 1e-9) << j;
  EXPECT_LT((ma.joint_positions - mi.joint_positions).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_GT((ma.joint_velocities - mi.joint_velocities).norm(), 0.0);
  // F/T: still the weight, off by the bias and the noise only.
  const double weight = r.robot.model.totalMass() * 9.81;
  EXPECT_NEAR(ma.left_foot_wrench[2] + ma.right_foot_wrench[2], weight, 0.12 * weight);  // +-10 % mass mismatch
  EXPECT_NE(ma.left_foot_wrench, mi.left_foot_wrench);
  // IMU: the ideal plant's is exact, the realistic one's close; at rest the accelerometer reads +g up.
  ASSERT_TRUE(mi.imu.valid);
  ASSERT_TRUE(ma.imu.valid);
  const Eigen::Matrix3d R_true = mi.true_X_WB.linear();
  EXPECT_LT(Eigen::AngleAxisd(mi.imu.orientation_WB.toRotationMatrix().transpose() * R_true).angle(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(ma.imu.orientation_WB.toRotationMatrix().transpose() * R_true).angle(), 0.03);
  std::printf("specific force in W: ideal %s, realistic %s\n", fmt(R_true * mi.imu.specific_force_B).c_str(), fmt(R_true * ma.imu.specific_force_B).c_str());
  // (the standing robot still sways a little: the base origin accelerates by a few cm/s^2)
  EXPECT_NEAR((R_true * mi.imu.specific_force_B).z(), 9.81, 0.05);
  EXPECT_LT((R_true * mi.imu.specific_force_B).head<2>().norm(), 0.15);
  EXPECT_NEAR((R_true * ma.imu.specific_force_B - Eigen::Vector3d(0, 0, 9.81)).norm(), 0.0, 0.4);
  EXPECT_LT(ma.imu.angular_velocity_B.norm(), 0.1);
}

TEST(PlantProfile, ImuHoldsItsSampleBetweenItsOwnTicks) {
  Robot r;
  const io::ConfigFile f = io::ConfigFile::parse(
      "[plant]\nprofile = \"ideal\"\n[plant.imu]\nrate_hz = 25.0\n", "test.toml");
  SimbodyPlant plant(r.robot, {}, PlantSetup::fromConfig(f.root()));
  plant.reset(r.X_WB, r.robot.home_posture);
  io::RobotMeasurement m = sized(plant.nJoints());
  plant.read(m);
  int fresh = 0;
  double last = m.imu.time_s;
  for (int k = 0; k < 40; ++k) {  // 0.4 s of 10 ms cycles: 10 samples of a 25 Hz IMU
    plant.waitForNextCycle();
    plant.read(m);
    ASSERT_TRUE(m.imu.valid);
    EXPECT_LE(m.imu.time_s, m.time_s + 1e-12);
    if (m.imu.time_s != last) ++fresh;
    last = m.imu.time_s;
  }
  EXPECT_EQ(fresh, 10);
}

TEST(PlantProfile, ForceTorqueSensorsSaturateAtTheirRange) {
  Robot r;
  const io::ConfigFile f = io::ConfigFile::parse(
      "[plant]\nprofile = \"ideal\"\n[plant.force_torque]\nforce_range_n = 100.0\ntorque_range_nm = 1.0\n", "test.toml");
  SimbodyPlant plant(r.robot, {}, PlantSetup::fromConfig(f.root()));
  plant.reset(r.X_WB, r.robot.home_posture);
  for (int k = 0; k < 20; ++k) plant.waitForNextCycle();
  io::RobotMeasurement m = sized(plant.nJoints());
  plant.read(m);
  EXPECT_EQ(m.left_foot_wrench[2], 100.0);  // each foot carries about 160 N
  EXPECT_EQ(m.right_foot_wrench[2], 100.0);
  EXPECT_LE(m.left_foot_wrench.tail<3>().cwiseAbs().maxCoeff(), 1.0);
}

TEST(PlantProfile, SoftGroundSinksByTheWeightOverTheStiffness) {
  Robot r;
  const io::ConfigFile f = io::ConfigFile::parse(
      "[plant]\nprofile = \"ideal\"\n[plant.terrain]\nstiffness_npm = 2e4\ndamping_nspm = 500.0\n", "test.toml");
  SimbodyPlant soft(r.robot, {}, PlantSetup::fromConfig(f.root())), rigid(r.robot, {});
  soft.reset(r.X_WB, r.robot.home_posture);
  rigid.reset(r.X_WB, r.robot.home_posture);
  for (int k = 0; k < 200; ++k) {
    soft.waitForNextCycle();
    rigid.waitForNextCycle();
  }
  ASSERT_FALSE(soft.fallState().fallen) << soft.fallState().reason;
  io::RobotMeasurement m = sized(soft.nJoints());
  soft.read(m);
  const double weight = r.robot.model.totalMass() * 9.81;
  EXPECT_NEAR(m.left_foot_wrench[2] + m.right_foot_wrench[2], weight, 0.02 * weight);
  // Eight corners share the weight: on softer ground each sinks m g / 8 (1 / k_soft - 1 / k_rigid) deeper
  // (the servos' compliance is the same on both; the load is not quite even between heel and toe).
  const double sink_soft = r.X_WB.translation().z() - soft.trueBasePose().translation().z();
  const double sink_rigid = r.X_WB.translation().z() - rigid.trueBasePose().translation().z();
  const double expected = weight / 8 * (1 / 2e4 - 1 / SimbodyPlantOptions{}.contact_stiffness_npm);
  std::printf("sink: soft %.4f m, rigid %.4f m, contact law %.4f m more\n", sink_soft, sink_rigid, expected);
  EXPECT_NEAR(sink_soft - sink_rigid, expected, 0.3 * expected);
}

TEST(PlantProfile, TerrainHeightsSlopeAndStep) {
  TerrainOptions t;
  t.slope_deg = 3;
  t.slope_start_m = 0.2;
  EXPECT_EQ(t.height(0.1, 0.0), 0.0);
  EXPECT_NEAR(t.height(1.2, 5.0), std::tan(3 * M_PI / 180), 1e-12);
  EXPECT_NEAR(t.normal(1.0, 0.0).x(), -std::sin(3 * M_PI / 180), 1e-12);
  t.slope_direction_deg = 90;  // rising to the left
  EXPECT_EQ(t.height(1.2, 0.0), 0.0);
  EXPECT_GT(t.height(0.0, 1.0), 0.0);
  TerrainOptions step;
  step.step_height_m = -0.015;
  step.step_distance_m = 0.3;
  EXPECT_EQ(step.height(0.29, 0), 0.0);
  EXPECT_EQ(step.height(0.31, 0), -0.015);
}

TEST(PlantProfile, ScheduledPushGivesTheImpulse) {
  // Floating in zero gravity, a 6 N s push on the base over 0.1 s: the robot's momentum grows by 6 N s.
  Robot r;
  const io::ConfigFile f = io::ConfigFile::parse(
      "[plant]\nprofile = \"ideal\"\n[plant.pushes.forward]\ntime_s = 0.05\nimpulse_ns = 6.0\nduration_s = 0.1\n"
      "direction_deg = 90.0\n",
      "test.toml");
  SimbodyPlantOptions opt;
  opt.gravity_mps2 = 0;
  SimbodyPlant plant(r.robot, opt, PlantSetup::fromConfig(f.root()));
  Eigen::Isometry3d X = r.X_WB;
  X.translation().z() += 1.0;
  plant.reset(X, r.robot.home_posture);
  for (int k = 0; k < 30; ++k) plant.waitForNextCycle();
  const Eigen::Vector3d v = plant.trueComVelocity();
  EXPECT_NEAR(v.y() * plant.plantMass(), 6.0, 0.06);
  EXPECT_NEAR(v.x(), 0.0, 1e-3);
}

TEST(PlantProfile, PhaseTriggeredPushWaitsForItsSupportPhase) {
  // Standing on both feet: a `double` push starts at the first cycle at or after its time; a `single`
  // push never does (no foot is ever unloaded); an unphased one at its time, as before.
  Robot r;
  const io::ConfigFile f = io::ConfigFile::parse(
      "[plant]\nprofile = \"ideal\"\n[plant.pushes.ds]\ntime_s = 0.105\nimpulse_ns = 0.5\nat_phase = \"double\"\n"
      "[plant.pushes.ss]\ntime_s = 0.05\nimpulse_ns = 0.5\nat_phase = \"single\"\n"
      "[plant.pushes.timed]\ntime_s = 0.2\nimpulse_ns = 0.5\n",
      "test.toml");
  SimbodyPlant plant(r.robot, {}, PlantSetup::fromConfig(f.root()));
  plant.reset(r.X_WB, r.robot.home_posture);
  for (int k = 0; k < 15; ++k) plant.waitForNextCycle();
  auto applied = plant.appliedPushes();
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].name, "ds");
  EXPECT_NEAR(applied[0].time_s, 0.11, 1e-9);  // the first 10 ms cycle after 0.105 s
  for (int k = 0; k < 15; ++k) plant.waitForNextCycle();
  applied = plant.appliedPushes();
  ASSERT_EQ(applied.size(), 2u);
  EXPECT_EQ(applied[1].name, "timed");
  EXPECT_NEAR(applied[1].time_s, 0.2, 1e-9);
  // Re-armed by reset.
  plant.reset(r.X_WB, r.robot.home_posture);
  EXPECT_TRUE(plant.appliedPushes().empty());
  EXPECT_FALSE(plant.fallState().fallen);
}

TEST(PlantProfile, BadValuesNameFileLineAndKey) {
  for (const auto& [text, key] :
       {std::pair{"[plant]\nprofile = \"perfect\"\n", "plant.profile"},
        std::pair{"[plant]\nlatency_cycles = 3\n", "plant.latency_cycles"},
        std::pair{"[plant]\n[plant.encoders]\nresolution_rad = -1.0\n", "plant.encoders.resolution_rad"},
        std::pair{"[plant]\n[plant.imu]\nrate_hz = \"fast\"\n", "plant.imu.rate_hz"},
        std::pair{"[plant]\n[plant.terrain]\nslope_deg = 40.0\n", "plant.terrain.slope_deg"},
        std::pair{"[plant]\n[plant.pushes.a]\nimpulse_ns = 4.0\n", "plant.pushes.a.time_s"},
        std::pair{"[plant]\n[plant.pushes.a]\ntime_s = 1.0\nimpulse_ns = 4.0\nat_phase = \"swing\"\n", "plant.pushes.a.at_phase"},
        std::pair{"[plant]\nnoise = 1.0\n", "plant.noise"}}) {
    const io::ConfigFile f = io::ConfigFile::parse(text, "bad.toml");
    try {
      PlantSetup::fromConfig(f.root());
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.file(), "bad.toml");
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

// Reflected inertia on one joint only: with Lambda = (M^-1)_jj measured on the plant without it (the
// acceleration per unit of servo torque), the armature identity (M + J e_j e_j^T) udot = f - C gives
// udot_j = a_j / (1 + J Lambda), a_j the acceleration without it. The plant's force element must match.
TEST(PlantProfile, ReflectedInertiaSlowsTheJointAsTheArmatureIdentitySays) {
  Robot r;
  const int elbow = r.robot.model.jointIndex("l_elbow");
  const double J = 0.02;
  model::RobotDescription robot = r.robot;
  for (model::JointGroup& g : robot.groups) g.reflected_inertia_kgm2 = 0;
  model::JointGroup probe = robot.groups[static_cast<std::size_t>(robot.joint_group[static_cast<std::size_t>(elbow)])];
  probe.name = "probe";
  probe.joints = {elbow};
  probe.reflected_inertia_kgm2 = J;
  robot.groups.push_back(probe);
  robot.joint_group[static_cast<std::size_t>(elbow)] = static_cast<int>(robot.groups.size()) - 1;
  PlantSetup with, without;
  with.profile.reflected_inertia = true;
  SimbodyPlantOptions opt;
  SimbodyPlant a(robot, opt, with), b(robot, opt, without);
  ASSERT_DOUBLE_EQ(a.reflectedInertia()[elbow], J);
  ASSERT_EQ(b.reflectedInertia().maxCoeff(), 0.0);
  ASSERT_EQ(a.reflectedInertia().sum(), J);
  Eigen::Isometry3d X = r.X_WB;
  X.translation().z() += 1.0;  // in the air: no contact force
  const double kp = b.servoKp()[elbow];
  double accel_without[2], accel_with = 0;
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd ref = r.robot.home_posture;
    ref[elbow] += 0.01 * (k + 1);  // servo torques kp * 0.01 and kp * 0.02, inside the effort limit
    b.reset(X, r.robot.home_posture);
    ASSERT_TRUE(b.writePositionReferences(ref));
    accel_without[k] = b.trueJointAccelerations()[elbow];
    if (k == 1) {
      a.reset(X, r.robot.home_posture);
      ASSERT_TRUE(a.writePositionReferences(ref));
      accel_with = a.trueJointAccelerations()[elbow];
    }
  }
  const double lambda = (accel_without[1] - accel_without[0]) / (kp * 0.01);
  ASSERT_GT(lambda, 0);
  const double expected = accel_without[1] / (1 + J * lambda);
  std::printf("elbow: Lambda %.2f 1/(kg m^2), udot without %.2f, with %.2f (identity %.2f) rad/s^2\n", lambda,
              accel_without[1], accel_with, expected);
  EXPECT_LT(accel_with, 0.8 * accel_without[1]);  // it does change the response
  EXPECT_NEAR(accel_with, expected, 1e-3 * std::abs(expected));
  // The other joints move as the coupled dynamics say, not as without: at least one differs.
  EXPECT_GT((a.trueJointAccelerations() - b.trueJointAccelerations()).norm(), 1e-3);
}

// A steady sideways push of 20 N on the standing robot: under the regularised law the loaded feet
// creep at about friction_transition * F_t / (mu fn) (0.05 m/s * 20 / 330 = 3 mm/s); the bristle model
// holds them (deflection F_t / (8 k_t) = 0.02 mm), as real feet do.
TEST(PlantProfile, BristleFrictionHoldsLoadedFeetThatTheRegularisedLawLetsCreep) {
  Robot r;
  double path[2] = {0, 0};
  for (int model = 0; model < 2; ++model) {
    SimbodyPlantOptions opt;
    opt.friction_model = model == 0 ? "regularised" : "bristle";
    PlantSetup setup;
    PushOptions push;
    push.name = "steady";
    push.time_s = 0.2;
    push.duration_s = 1.0;
    push.impulse_ns = 20.0;  // 20 N for 1 s
    push.direction_deg = 90;
    setup.pushes.push_back(push);
    SimbodyPlant plant(r.robot, opt, setup);
    plant.reset(r.X_WB, r.robot.home_posture);
    for (int k = 0; k < 120; ++k) plant.waitForNextCycle();
    ASSERT_FALSE(plant.fallState().fallen) << plant.fallState().reason;
    path[model] = plant.footSlip().path_m[0] + plant.footSlip().path_m[1];
  }
  std::printf("loaded feet slip under 20 N for 1 s: regularised %.2f mm, bristle %.3f mm\n", 1e3 * path[0], 1e3 * path[1]);
  // Measured 7.2 mm against 0.38 mm (the sole origins' path also counts the feet rocking as the push
  // starts): bounds well apart from both.
  EXPECT_GT(path[0], 2e-3);
  EXPECT_LT(path[1], 0.1 * path[0]);
}

TEST(PlantProfile, ReflectedInertiaIsReadFromTheRobotAndValidated) {
  Robot r;
  for (const model::JointGroup& g : r.robot.groups) EXPECT_GT(g.reflected_inertia_kgm2, 0) << g.name;
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  std::string t(std::istreambuf_iterator<char>(in), {});
  const std::string key = "reflected_inertia_kgm2 = 0.05";
  t.replace(t.find(key), key.size(), "reflected_inertia_kgm2 = -0.05");
  t.replace(t.find("urdf = \"icub.urdf\""), 18, "urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"");
  const auto path = std::filesystem::temp_directory_path() / ("telewalk_bad_reflected_inertia_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  try {
    model::RobotDescription::load(path);
    ADD_FAILURE() << "accepted a negative reflected inertia";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "joint_groups.legs.reflected_inertia_kgm2") << e.what();
    EXPECT_GT(e.line(), 0) << e.what();
  }
  std::filesystem::remove(path);
  // The realistic profile simulates it, the ideal does not; [plant] can switch it.
  const io::ConfigFile f = io::ConfigFile::parse("[plant]\nprofile = \"realistic\"\nreflected_inertia = false\n", "p.toml");
  EXPECT_FALSE(PlantSetup::fromConfig(f.root()).profile.reflected_inertia);
  const io::ConfigFile g = io::ConfigFile::parse("[plant]\nprofile = \"realistic\"\n", "p.toml");
  EXPECT_TRUE(PlantSetup::fromConfig(g.root()).profile.reflected_inertia);
}

TEST(PlantProfile, SimIntegratorSettingsAreValidated) {
  for (const auto& [text, key] :
       {std::pair{"[sim]\nfixed_step_s = 0.003\n", "sim.fixed_step_s"},
        std::pair{"[sim]\nfixed_step_s = -0.001\n", "sim.fixed_step_s"},
        std::pair{"[sim]\nintegrator = \"semi-explicit-euler\"\n", "sim.integrator"},
        std::pair{"[sim]\nintegrator = \"verlet\"\n", "sim.integrator"}}) {
    const io::ConfigFile f = io::ConfigFile::parse(text, "bad.toml");
    try {
      SimbodyPlantOptions::fromConfig(f.root().table("sim"));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
  const io::ConfigFile ok = io::ConfigFile::parse("[sim]\nintegrator = \"semi-explicit-euler\"\nfixed_step_s = 0.001\n", "ok.toml");
  EXPECT_EQ(SimbodyPlantOptions::fromConfig(ok.root().table("sim")).fixed_step_s, 0.001);
}

}  // namespace
}  // namespace telewalk::sim
