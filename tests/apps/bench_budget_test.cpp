// telewalk bench budget: output structure and bad input (timing figures come from runs, not tests).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "apps/machine_interruptions.hpp"
#include "cli_support.hpp"
#include "io/json_reader.hpp"

namespace {

using telewalk::testing::runTelewalk;

TEST(BenchBudget, ReportsEveryRateAndCoreModeAsJson) {
  const auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR
                             "/config/walk_short.toml --solvers active-set --cycles 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  for (const char* rate : {"\"rate_hz\":100", "\"rate_hz\":500", "\"rate_hz\":1000"})
    EXPECT_NE(r.out.find(rate), std::string::npos) << rate << "\n" << r.out;
  EXPECT_NE(r.out.find("\"cores\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"cores\":2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"deadline_misses_per_10000\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"held_references\":0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"machine_interruptions\":{\"measured_s\":"), std::string::npos) << r.out;
}

// The interruption count of the benchmark reports: with a 0 us threshold every clock read is a "gap"
// (nearly all the time counted), with a 1 s threshold none is.
TEST(MachineInterruptions, CountsGapsAboveTheThreshold) {
  const auto all = telewalk::apps::measureInterruptions(0.05, 0.0);
  EXPECT_GE(all.seconds, 0.05);
  EXPECT_LT(all.seconds, 0.5);
  EXPECT_GT(all.count, 1000);
  EXPECT_NEAR(all.per_s, static_cast<double>(all.count) / all.seconds, 1e-9 * all.per_s);
  EXPECT_GT(all.stolen_fraction, 0.5);
  EXPECT_LE(all.stolen_fraction, 1.0 + 1e-9);
  EXPECT_LE(all.median_us, all.p99_us);
  const auto none = telewalk::apps::measureInterruptions(0.05, 1e6);
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.stolen_fraction, 0.0);
  EXPECT_NE(telewalk::apps::describe(none).find("0 per s"), std::string::npos) << telewalk::apps::describe(none);
}

TEST(BenchBudget, RealTimeRowsReportWhatWasApplied) {
  const auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR
                             "/config/walk_short.toml --solvers active-set --cycles 50 --rates 200 --cores 1 "
                             "--realtime both --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"realtime\":false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"realtime\":true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SCHED_FIFO 80"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mlockall"), std::string::npos) << r.out;
}

TEST(BenchBudget, TwoThreadsPutThePlannerAndTheMpcOnTheWorker) {
  // 150 paced cycles at 200 Hz (0.75 s): the goal at cycle 50 is planned on the worker, the MPC's QPs
  // are solved there, and the row says so; one thread has no worker object.
  const auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR
                             "/config/walk_short.toml --solvers active-set --cycles 150 --rates 200 --cores 2 "
                             "--threads both --dcm mpc --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"dcm_controller\":\"mpc\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"threads\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"threads\":2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"plan_requests\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"plans_installed\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"mpc_samples\":150"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"worker\""), r.out.rfind("\"worker\"")) << "one worker object, on the 2-thread row";
  const auto bad = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --threads 3");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

// Issue 28: each row's verdict follows from its own figures (fits: p99 within the period and no held
// reference; the margin is the share of the period left at p99), and --report writes every cycle and a
// plot with the period drawn.
TEST(BenchBudget, VerdictPerRowAndAReportWithThePeriod) {
  const auto dir = telewalk::testing::freshTestFolder("telewalk_budget_report_");
  const auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR
                             "/config/walk_short.toml --solvers active-set --cycles 50 --rates 200,1000 --cores 1 --json "
                             "--report " + (dir / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = telewalk::io::FlatJson::parse(r.out);
  ASSERT_EQ(j.arraySize("results"), 2) << r.out;
  for (int k = 0; k < 2; ++k) {
    const std::string row = "results[" + std::to_string(k) + "].";
    const double share = j.number(row + "period_share_p99", -1);
    const bool fits = share <= 1.0 && j.number(row + "held_references", -1) == 0;
    EXPECT_EQ(j.boolean(row + "fits"), fits) << r.out;
    EXPECT_NEAR(j.number(row + "margin_p99", -9), 1.0 - share, 1e-12) << r.out;
    EXPECT_EQ(j.string(row + "verdict").rfind(fits ? "fits" : "does not fit", 0), 0u) << r.out;
  }
  const std::string csv = telewalk::testing::readAll(dir / "report" / "cycle_times.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 50) << "a header and every cycle of both rows";
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "cycle_times.png")) << telewalk::testing::readAll(dir / "report" / "plot.log");
  EXPECT_NE(telewalk::testing::readAll(dir / "report" / "plot.py").find("axvline(period_us"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(BenchBudget, TextTableAndBadInput) {
  auto r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR
                       "/config/walk_short.toml --solvers active-set --cycles 50 --rates 200 --cores 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("misses/10000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("active-set       1       1 off     200"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict"), std::string::npos) << r.out;
  r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --solvers nope --cycles 50");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
  r = runTelewalk("bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --rates -5 --cycles 50");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
