// Issue 30: the scripted short walk (config/walk_short.toml, realistic plant, active-set) on a simulated
// robot that does not wait for the controller. Profile mode with synthetic cycle times makes it
// deterministic and independent of this machine's load: a controller whose cycles take 0.2 ms walks
// as the ideal one does; one whose cycles take 15 ms at 100 Hz (every cycle a deadline miss, the
// references 15 ms old when applied and the controller effectively at 50 Hz) walks measurably worse
// or falls, and the summary says why. The measured mode's plumbing (JSON, a profile written by one
// run and replayed by another) is checked through the command line.
#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

#include "apps/cli_support.hpp"
#include "runtime/walk_run.hpp"
#include "sim/cycle_timing.hpp"

namespace telewalk::runtime {
namespace {

// config/walk_short.toml with its [sim] timing line replaced by `timing_lines`, in a private temp file.
std::filesystem::path shortWalkTimed(const std::string& name, const std::string& timing_lines) {
  std::string t = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  t.replace(t.find("\"../models/icub/robot.toml\""), 27, "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  const std::string line = "timing = \"measured\"";
  const auto p = t.find(line);
  EXPECT_NE(p, std::string::npos);
  t.replace(p, line.size(), timing_lines);
  for (const std::string key : {"\ndeadline_policy = \"hold\"", "\ncpu_scale = 1.0"}) {  // the shipped ones
    const auto k = t.find(key);
    EXPECT_NE(k, std::string::npos) << key;
    t.erase(k, key.size());
    t.insert(k, "\n#");
  }
  const auto path = std::filesystem::temp_directory_path() /
                    ("telewalk_time_true_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << t;
  return path;
}

WalkSummary walkTimed(const std::string& name, const std::string& timing_lines) {
  WalkRunOptions opt;
  opt.config = shortWalkTimed(name, timing_lines);
  const WalkSummary s = runWalk(opt);
  std::filesystem::remove(opt.config);
  std::printf("%s: fell %d (%.2f s, %s), completed %d, final error %.4f m, CoM RMS %.4f m, misses %ld of %ld cycles, "
              "boundaries held %ld, dropped %ld, delay p50 %.2f ms\n",
              name.c_str(), s.fell, s.fall_time_s, s.fall_reason.c_str(), s.scenario_completed, s.final_position_error_m,
              s.com_rms_m, s.timing.deadline_misses, s.timing.cycles, s.timing.missed_boundaries,
              s.timing.dropped_references, s.timing.delay_ms.p50);
  return s;
}

TEST(TimeTrueWalk, FastAndSlowControllersInProfileMode) {
  // Fast: 0.2 ms per cycle (active-set's measured cycle is 0.08-0.15 ms here).
  const WalkSummary fast = walkTimed("fast", "timing = \"profile\"\nconstant_cycle_time_s = 0.0002");
  EXPECT_EQ(fast.timing.mode, "profile");
  EXPECT_FALSE(fast.fell) << fast.fall_reason;
  EXPECT_TRUE(fast.scenario_completed);
  EXPECT_EQ(fast.timing.deadline_misses, 0);
  EXPECT_EQ(fast.timing.cycles, fast.cycles);
  // Applied 0.2 ms after the measurement, which is one cycle (10 ms) old on the realistic plant.
  EXPECT_NEAR(fast.timing.delay_ms.p50, 10.2, 1e-6);
  EXPECT_NEAR(fast.timing.computation_ms.max, 0.2, 1e-9);
  // Measured 2026-12-18: 0.02-0.03 m (the ideal-timing walk_short: 0.021 m); the issue's goal is 0.1 m.
  EXPECT_LT(fast.final_position_error_m, 0.06);

  // Slow: 15 ms per cycle at 100 Hz, the late references applied on arrival ("hold").
  const WalkSummary slow = walkTimed("slow_hold", "timing = \"profile\"\nconstant_cycle_time_s = 0.015");
  EXPECT_EQ(slow.timing.deadline_misses, slow.timing.cycles);  // every cycle
  EXPECT_EQ(slow.timing.missed_boundaries, slow.timing.cycles);
  EXPECT_NEAR(slow.timing.delay_ms.p50, 25.0, 1e-6);  // 10 ms of sensor latency + 15 ms of computation
  // The controller ran half as often as the robot's clock: cycles ~ simulated time / 20 ms.
  EXPECT_NEAR(static_cast<double>(slow.cycles), slow.simulated_s / 0.02, 2.0);
  // Too slow: it falls, or walks clearly worse than the fast one.
  EXPECT_TRUE(slow.fell || !slow.scenario_completed || slow.com_rms_m > 1.5 * fast.com_rms_m)
      << "slow CoM RMS " << slow.com_rms_m << " vs fast " << fast.com_rms_m;

  // The same 15 ms with "skip-next": no reference ever reaches the servos, the robot stands on its
  // start references and the walk cannot complete.
  const WalkSummary skip = walkTimed("slow_skip", "timing = \"profile\"\nconstant_cycle_time_s = 0.015\n"
                                                  "deadline_policy = \"skip-next\"");
  EXPECT_EQ(skip.timing.dropped_references, skip.timing.cycles);
  EXPECT_FALSE(skip.scenario_completed);
  EXPECT_LT(skip.distance_walked_m, 0.05);
  // Its script (the plan) ran to the end: it is refused as completed because the robot stayed 0.5 m
  // behind its plan.
  EXPECT_GT(skip.plan_final_error_m, 0.25);
  bool said = false;
  for (const std::string& w : skip.warnings) said = said || w.find("not completed") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_LT(fast.plan_final_error_m, 0.05);
}

TEST(TimeTrueWalk, MeasuredRunWritesAProfileThatAnotherRunReplays) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_time_true_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string profile = (dir / "profile.toml").string();
  const auto m = testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --json "
                                      "--write-timing-profile " + profile);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  for (const char* key : {"\"timing\":{\"mode\":\"measured\"", "\"deadline_misses\"", "\"measurement_to_reference_ms\"",
                          "\"computation_ms\""})
    EXPECT_NE(m.out.find(key), std::string::npos) << key << "\n" << m.out;
  const sim::CycleTimeProfile p = sim::CycleTimeProfile::load(profile);
  EXPECT_EQ(p.solver, "active-set");
  EXPECT_DOUBLE_EQ(p.period_s, 0.01);
  EXPECT_GT(p.cycle_times_s.size(), 500u);
  // The same walk replaying that profile, three times as slow (cpu_scale), twice: the same outcome.
  const auto cfg = shortWalkTimed("replay", "timing = \"profile\"\ntiming_profile = \"" + profile + "\"\ncpu_scale = 3.0");
  const auto a = testing::runTelewalk("walk --config " + cfg.string() + " --json");
  const auto b = testing::runTelewalk("walk --config " + cfg.string() + " --json");
  EXPECT_NE(a.out.find("\"mode\":\"profile\""), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("\"cpu_scale\":3"), std::string::npos) << a.out;
  auto field = [](const std::string& json, const std::string& key) {
    const auto i = json.find("\"" + key + "\":");
    return i == std::string::npos ? std::string("?") : json.substr(i, json.find_first_of(",}", i) - i);
  };
  for (const char* key : {"final_position_error_m", "com_rms_m", "deadline_misses", "distance_walked_m"})
    EXPECT_EQ(field(a.out, key), field(b.out, key)) << key;  // deterministic, whatever the machine does
  // --write-timing-profile needs a measured run: refused with exit code 2 otherwise.
  const auto refused = testing::runTelewalk("walk --config " + cfg.string() + " --write-timing-profile " + profile);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  const auto bad = testing::runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --timing fast");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--timing"), std::string::npos) << bad.err;
  std::filesystem::remove(cfg);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace telewalk::runtime
