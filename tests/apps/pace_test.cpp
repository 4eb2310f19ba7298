// walk --pace (issue 28: `walk --view` ran at 0.2 wall s per simulated s, too fast to watch): the run
// takes at least simulated / pace wall seconds. Only a lower bound is checked (load can only slow a
// run down), so the test cannot fail on a busy machine; an unpaced walk_short takes about 2 s here.
#include <gtest/gtest.h>

#include <chrono>
#include <regex>
#include <string>

#include "cli_support.hpp"

using telewalk::testing::runTelewalk;

TEST(WalkPace, APacedRunTakesAtLeastItsSimulatedTimeOverThePace) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --pace 2 --json");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"simulated_s\":([0-9.]+)"))) << r.out.substr(0, 400);
  const double simulated_s = std::stod(m[1]);
  ASSERT_GT(simulated_s, 5.0);
  EXPECT_GE(wall_s, 0.98 * simulated_s / 2.0) << "simulated " << simulated_s << " s in " << wall_s << " s of wall time";
  EXPECT_NE(r.out.find("\"pace\":2"), std::string::npos) << r.out.substr(0, 400);
  // A pace of 0 or a negative one: 0 is unpaced, negative is refused by the option.
  EXPECT_EQ(runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --pace -1").exit_code, 2);
}
