// Time-true simulation (issue 30): the time-true robot applies each cycle's references at cycle start +
// computation time, handles overruns as a control board does, and its profile, config and measured
// modes. A recording robot stands in for the plant here (every integration target and every reference
// write, with its simulated time), so the timeline is checked exactly; the Simbody plant's part
// (integrateWithinPeriod) is checked at the end.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>
#include <vector>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/stance.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/simbody_plant.hpp"
#include "icub_on_the_ground.hpp"
#include "support/alloc_counter.hpp"

namespace telewalk::sim {
namespace {

// A simulated robot that integrates nothing: it records when references were applied.
class RecordingRobot final : public SimulatedRobot {
 public:
  explicit RecordingRobot(double period) : period_(period) { writes.reserve(1000); }
  int nJoints() const override { return 2; }
  bool read(io::RobotMeasurement& m) override {
    m.time_s = start_;
    return true;
  }
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q) override {
    writes.push_back({now_, q[0]});
    return true;
  }
  void waitForNextCycle() override {
    start_ += period_;
    now_ = start_;
    ++boundaries;
  }
  double periodSeconds() const override { return period_; }
  std::string describe() const override { return "recording robot"; }
  void integrateWithinPeriod(double t) override {
    ASSERT_GE(t, now_);
    ASSERT_LE(t, start_ + period_ + 1e-12);
    now_ = t;
  }
  double cycleStartTime() const override { return start_; }
  bool hasFallen() const override { return false; }
  // Ground truth the time-true robot never asks for.
  void reset(const Eigen::Isometry3d&, const Eigen::VectorXd&) override {}
  const FallState& fallState() const override { return fall_; }
  double time() const override { return now_; }
  double integrationWallSeconds() const override { return 0; }
  Eigen::Isometry3d trueBasePose() const override { return Eigen::Isometry3d::Identity(); }
  Eigen::Vector3d trueComVelocity() const override { return Eigen::Vector3d::Zero(); }
  double plantMass() const override { return 0; }
  std::vector<AppliedPush> appliedPushes() const override { return {}; }
  const FootSlip& footSlip() const override { return slip_; }
  void push(const Eigen::Vector3d&, double) override {}

  struct Write {
    double t_s, value;
  };
  std::vector<Write> writes;
  int boundaries = 0;

 private:
  double period_, start_ = 0, now_ = 0;
  FallState fall_;
  FootSlip slip_;
};

CycleTimingOptions constant(double c, DeadlinePolicy policy = DeadlinePolicy::Hold) {
  CycleTimingOptions o;
  o.mode = TimingMode::Profile;
  o.constant_cycle_time_s = c;
  o.deadline_policy = policy;
  return o;
}

// Runs `cycles` controller cycles; cycle k writes the value k. Returns the cycle start times read.
std::vector<double> run(TimeTrueRobot& robot, int cycles) {
  io::RobotMeasurement m;
  std::vector<double> starts;
  Eigen::VectorXd q(2);
  for (int k = 0; k < cycles; ++k) {
    robot.read(m);
    starts.push_back(m.time_s);
    q.setConstant(k);
    robot.writePositionReferences(q);
    robot.waitForNextCycle();
  }
  return starts;
}

TEST(TimeTrueRobot, ReferencesArriveAfterTheComputationWithinThePeriod) {
  RecordingRobot plant(0.01);
  TimeTrueRobot robot(plant, constant(0.003), nullptr, 100);
  const std::vector<double> starts = run(robot, 5);
  ASSERT_EQ(plant.writes.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(starts[k], 0.01 * k, 1e-12);                 // one cycle per period
    EXPECT_NEAR(plant.writes[k].t_s, 0.01 * k + 0.003, 1e-12);  // 3 ms after the measurement
    EXPECT_EQ(plant.writes[k].value, k);
  }
  EXPECT_EQ(robot.counters().deadline_misses, 0);
  EXPECT_EQ(robot.counters().missed_boundaries, 0);
  for (double d : robot.measurementToReferenceDelays()) EXPECT_NEAR(d, 0.003, 1e-12);
}

TEST(TimeTrueRobot, AnOverrunHoldsTheLastReferencesAndTheNextCycleStartsAtTheNextBoundary) {
  RecordingRobot plant(0.01);
  TimeTrueRobot robot(plant, constant(0.015), nullptr, 100);
  const std::vector<double> starts = run(robot, 4);
  // 15 ms on a 10 ms period: each cycle misses one boundary; its references arrive 5 ms into the next
  // period and the next cycle reads at the boundary after that, so the controller runs at 50 Hz.
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(starts[k], 0.02 * k, 1e-12);
    EXPECT_NEAR(plant.writes[k].t_s, 0.02 * k + 0.015, 1e-12);
  }
  EXPECT_EQ(robot.counters().deadline_misses, 4);
  EXPECT_EQ(robot.counters().missed_boundaries, 4);
  EXPECT_EQ(robot.counters().dropped_references, 0);
  EXPECT_EQ(plant.boundaries, 8);
}

TEST(TimeTrueRobot, SkipNextDropsLateReferences) {
  RecordingRobot plant(0.01);
  TimeTrueRobot robot(plant, constant(0.025, DeadlinePolicy::SkipNext), nullptr, 100);
  const std::vector<double> starts = run(robot, 3);
  EXPECT_TRUE(plant.writes.empty());  // every answer came late: the servos never got one
  EXPECT_EQ(robot.counters().dropped_references, 3);
  EXPECT_EQ(robot.counters().missed_boundaries, 6);  // 25 ms: two boundaries passed per cycle
  EXPECT_NEAR(starts[2], 0.06, 1e-12);
}

TEST(TimeTrueRobot, ExactlyOnePeriodIsOnTime) {
  RecordingRobot plant(0.01);
  TimeTrueRobot robot(plant, constant(0.01), nullptr, 10);
  const std::vector<double> starts = run(robot, 3);
  EXPECT_EQ(robot.counters().deadline_misses, 0);
  EXPECT_NEAR(starts[2], 0.02, 1e-12);
  EXPECT_NEAR(plant.writes[1].t_s, 0.02, 1e-12);  // at the boundary, before the next sample
}

TEST(TimeTrueRobot, CpuScaleMultipliesTheComputation) {
  RecordingRobot plant(0.01);
  CycleTimingOptions o = constant(0.004);
  o.cpu_scale = 3.0;  // a computer three times as slow: 12 ms, a miss
  TimeTrueRobot robot(plant, o, nullptr, 10);
  run(robot, 2);
  EXPECT_EQ(robot.counters().deadline_misses, 2);
  EXPECT_NEAR(plant.writes[0].t_s, 0.012, 1e-12);
  EXPECT_NEAR(robot.computationTimes()[0], 0.012, 1e-12);
}

TEST(TimeTrueRobot, NoReferencesWrittenMeansNoneApplied) {
  RecordingRobot plant(0.01);
  TimeTrueRobot robot(plant, constant(0.002), nullptr, 10);
  io::RobotMeasurement m;
  robot.read(m);
  Eigen::VectorXd bad(2);
  bad << 1, std::nan("");
  EXPECT_FALSE(robot.writePositionReferences(bad));             // refused as the robot would
  EXPECT_FALSE(robot.writePositionReferences(Eigen::VectorXd::Zero(3)));
  // A robot without joint torque control: the time-true robot says so and refuses the command too.
  EXPECT_FALSE(robot.supportsTorqueCommands());
  io::JointTorqueCommand torque;
  torque.resize(2);
  EXPECT_TRUE(torque.isValid(2));
  EXPECT_FALSE(robot.writeTorqueCommand(torque));
  robot.waitForNextCycle();
  EXPECT_TRUE(plant.writes.empty());
  EXPECT_EQ(robot.counters().cycles, 1);
}

TEST(TimeTrueRobot, MeasuredModeTimesTheControlThread) {
  RecordingRobot plant(0.01);
  CycleTimingOptions o;
  o.mode = TimingMode::Measured;
  o.cpu_scale = 2.0;
  TimeTrueRobot robot(plant, o, nullptr, 10);
  io::RobotMeasurement m;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  robot.read(m);
  // At least 2 ms of computation (more on a loaded machine: only the lower bound is asserted).
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(2)) {
  }
  robot.writePositionReferences(q);
  std::this_thread::sleep_for(std::chrono::milliseconds(3));  // after the write: not computation
  robot.waitForNextCycle();
  ASSERT_EQ(robot.measuredWallTimes().size(), 1u);
  const double wall = robot.measuredWallTimes()[0];
  EXPECT_GE(wall, 0.002);
  EXPECT_NEAR(robot.computationTimes()[0], 2 * wall, 1e-12);
  EXPECT_NEAR(plant.writes[0].t_s, 2 * wall, 1e-12);  // hold: applied when the (scaled) computation ended
}

TEST(TimeTrueRobot, ProfilePlaysInOrderFromASeededStart) {
  CycleTimeProfile p;
  p.period_s = 0.01;
  p.cycle_times_s = {0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.007};
  CycleTimingOptions o;
  o.mode = TimingMode::Profile;
  o.profile = "profile.toml";
  std::vector<double> first;
  for (std::uint64_t seed : {1ULL, 1ULL, 2ULL, 3ULL}) {
    o.seed = seed;
    RecordingRobot plant(0.01);
    TimeTrueRobot robot(plant, o, &p, 20);
    run(robot, 9);
    const std::vector<double>& c = robot.computationTimes();
    // In profile order, wrapping around.
    for (std::size_t k = 1; k < c.size(); ++k) {
      const double expected = c[k - 1] >= 0.007 - 1e-12 ? 0.001 : c[k - 1] + 0.001;
      EXPECT_NEAR(c[k], expected, 1e-12);
    }
    first.push_back(c[0]);
  }
  EXPECT_EQ(first[0], first[1]);  // the same seed, the same run
  EXPECT_TRUE(first[2] != first[0] || first[3] != first[0]);  // another seed starts elsewhere
}

TEST(TimeTrueRobot, TheLoopAllocatesNothing) {
  TELEWALK_REQUIRE_ALLOCATION_COUNTING();
  RecordingRobot plant(0.01);
  CycleTimingOptions o;
  o.mode = TimingMode::Measured;
  TimeTrueRobot robot(plant, o, nullptr, 200);
  io::RobotMeasurement m;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  telewalk::testing::AllocationCounter count;
  for (int k = 0; k < 150; ++k) {  // the recording robot's own buffer was reserved for 1000 writes
    robot.read(m);
    robot.writePositionReferences(q);
    robot.waitForNextCycle();
  }
  EXPECT_EQ(count.count(), 0u);
}

TEST(CycleTimeProfile, RoundTripsAndRefusesBadFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("telewalk_cycle_timing_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  CycleTimeProfile p;
  p.solver = "ipopt";
  p.period_s = 0.002;
  p.source = "test";
  p.cycle_times_s = {1e-4, 2.5e-3, 0.0123456789, 7e-5, 1e-4, 1e-4, 1e-4, 1e-4, 3e-4};
  p.write(dir / "p.toml");
  const CycleTimeProfile q = CycleTimeProfile::load(dir / "p.toml");
  EXPECT_EQ(q.solver, "ipopt");
  EXPECT_DOUBLE_EQ(q.period_s, 0.002);
  ASSERT_EQ(q.cycle_times_s.size(), p.cycle_times_s.size());
  for (std::size_t i = 0; i < p.cycle_times_s.size(); ++i) EXPECT_NEAR(q.cycle_times_s[i], p.cycle_times_s[i], 1e-12);
  auto refused = [&](const std::string& text, const std::string& key) {
    std::ofstream(dir / "bad.toml") << text;
    try {
      (void)CycleTimeProfile::load(dir / "bad.toml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001, -0.002]\n", "cycle_times_s");
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001, nan]\n", "cycle_times_s");
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001, inf]\n", "cycle_times_s");
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = []\n", "cycle_times_s");
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001, \"x\"]\n", "cycle_times_s");
  refused("[cycle_time_profile]\ncycle_times_s = [0.001]\n", "period_s");
  refused("[cycle_time_profile]\nperiod_s = 0.01\ncycle_times_s = [0.001]\nspeed = 2\n", "speed");
  refused("cycle_times_s = [0.001]\n", "cycle_time_profile");
  std::filesystem::remove_all(dir);
}

TEST(CycleTimingOptions, ValidatedAtLoad) {
  auto load = [](const std::string& text) {
    const io::ConfigFile f = io::ConfigFile::parse("[sim]\n" + text, "walk.toml");
    return CycleTimingOptions::fromConfig(f.root().table("sim"));
  };
  EXPECT_EQ(load("").mode, TimingMode::Measured);  // the default: the robot does not wait
  EXPECT_EQ(load("timing = \"ideal\"\n").mode, TimingMode::Ideal);
  const CycleTimingOptions c = load("timing = \"profile\"\nconstant_cycle_time_s = 0.015\ndeadline_policy = \"skip-next\"\n");
  EXPECT_EQ(c.mode, TimingMode::Profile);
  EXPECT_DOUBLE_EQ(c.constant_cycle_time_s, 0.015);
  EXPECT_EQ(c.deadline_policy, DeadlinePolicy::SkipNext);
  auto refused = [&](const std::string& text, const std::string& key) {
    try {
      (void)load(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), "sim." + key) << e.what();
      EXPECT_EQ(e.file(), "walk.toml");
    }
  };
  refused("timing = \"fast\"\n", "timing");
  refused("timing = \"profile\"\n", "timing");  // no profile and no constant
  refused("timing = \"profile\"\nconstant_cycle_time_s = 0.01\ntiming_profile = \"p.toml\"\n", "timing");
  refused("timing = \"profile\"\nconstant_cycle_time_s = -0.01\n", "constant_cycle_time_s");
  refused("timing = \"profile\"\nconstant_cycle_time_s = inf\n", "constant_cycle_time_s");
  refused("timing = \"profile\"\ntiming_profile = \"/nonexistent/p.toml\"\n", "timing_profile");
  refused("timing = \"measured\"\ncpu_scale = 0\n", "cpu_scale");
  refused("timing = \"measured\"\ncpu_scale = nan\n", "cpu_scale");
  refused("timing = \"measured\"\nconstant_cycle_time_s = 0.01\n", "constant_cycle_time_s");
  refused("timing = \"ideal\"\ncpu_scale = 2\n", "cpu_scale");
  refused("deadline_policy = \"later\"\n", "deadline_policy");
}

// The Simbody plant's part: references written after integrateWithinPeriod act from that instant.
struct Robot : testing::IcubOnTheGround {
  Robot() { X_WB.translation().z() += 1.0; }  // in the air: the arm alone moves
};

TEST(SimbodyPlantTimeTrue, ReferencesActFromTheirArrivalAndBoundariesStayOnTheGrid) {
  Robot r;
  const int elbow = r.robot.model.jointIndex("l_elbow");
  SimbodyPlantOptions opt;
  opt.gravity_mps2 = 0;
  opt.exact_reference_times = true;  // as the time-true robot's session sets it
  // Elbow angle after one period, references stepped by 0.2 rad at 0, 2, 5, 8 ms into it (and never).
  std::vector<double> q;
  for (double arrival : {0.0, 0.002, 0.005, 0.008, -1.0}) {
    SimbodyPlant plant(r.robot, opt);
    plant.reset(r.X_WB, r.robot.home_posture);
    plant.waitForNextCycle();
    Eigen::VectorXd ref = r.robot.home_posture;
    ref[elbow] += 0.2;
    if (arrival >= 0) {
      plant.integrateWithinPeriod(plant.cycleStartTime() + arrival);
      plant.writePositionReferences(ref);
    }
    plant.waitForNextCycle();
    EXPECT_DOUBLE_EQ(plant.time(), 0.02);  // the boundary, whatever happened within the period
    io::RobotMeasurement m;
    m.joint_positions.resize(plant.nJoints());
    m.joint_velocities.resize(plant.nJoints());
    plant.read(m);
    q.push_back(m.true_joint_positions[elbow] - r.robot.home_posture[elbow]);
  }
  std::printf("elbow after one period, references at 0/2/5/8 ms/never: %.6f %.6f %.6f %.6f %.6f rad\n", q[0], q[1],
              q[2], q[3], q[4]);
  // Later references, less motion by the boundary: strictly ordered, and none without references.
  for (std::size_t i = 1; i < q.size(); ++i) EXPECT_LT(q[i], q[i - 1] - 1e-7) << i;
  EXPECT_NEAR(q[4], 0.0, 1e-9);
}

TEST(SimbodyPlantTimeTrue, ZeroComputationTimeIsTheIdealPlantBitForBit) {
  Robot r;
  r.X_WB.translation().z() -= 1.0;  // standing on the ground, contact included
  const int knee = r.robot.model.jointIndex("l_knee");
  SimbodyPlantOptions opt;
  opt.exact_reference_times = true;  // both: the step grid is the only difference this test may not see
  SimbodyPlant ideal(r.robot, opt), timed(r.robot, opt);
  ideal.reset(r.X_WB, r.robot.home_posture);
  timed.reset(r.X_WB, r.robot.home_posture);
  TimeTrueRobot robot(timed, constant(0.0), nullptr, 100);
  io::RobotMeasurement a, b;
  for (io::RobotMeasurement* m : {&a, &b}) {
    m->joint_positions.resize(ideal.nJoints());
    m->joint_velocities.resize(ideal.nJoints());
  }
  for (int k = 0; k < 50; ++k) {
    ideal.read(a);
    robot.read(b);
    Eigen::VectorXd ref = r.robot.home_posture;
    ref[knee] += 0.002 * k;
    ideal.writePositionReferences(ref);
    robot.writePositionReferences(ref);
    ideal.waitForNextCycle();
    robot.waitForNextCycle();
  }
  ideal.read(a);
  robot.read(b);
  EXPECT_EQ(a.time_s, b.time_s);
  for (int j = 0; j < ideal.nJoints(); ++j) EXPECT_EQ(a.true_joint_positions[j], b.true_joint_positions[j]) << j;
  EXPECT_EQ((a.true_X_WB.translation() - b.true_X_WB.translation()).norm(), 0.0);
}

}  // namespace
}  // namespace telewalk::sim
