// telewalk plot on a small synthetic log (scipy): every expected PNG is written with its fixed size
// (read from the IHDR chunk); missing or invalid logs are refused with exit code 2.
#include "plot_support.hpp"

using namespace telewalk::testing;

TEST(PlotCommand, WritesEveryFigureWithItsSizeFromASyntheticLog) {
  const fs::path dir = freshDir("telewalk_plot_synthetic");
  makeSyntheticLog(dir / "log.mat");
  const auto r = runTelewalk("plot " + (dir / "log.mat").string() + " --out " + (dir / "figs").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectFigures(dir / "figs");
  for (const auto& [name, size] : kFigures) EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(PlotCommand, JsonListsTheFiguresWritten) {
  const fs::path dir = freshDir("telewalk_plot_json");
  makeSyntheticLog(dir / "log.mat");
  const auto r = runTelewalk("plot " + (dir / "log.mat").string() + " --out " + (dir / "figs").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  for (const auto& [name, size] : kFigures) EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
  fs::remove_all(dir);
}

TEST(PlotCommand, MissingOrInvalidLogIsBadInput) {
  const fs::path dir = freshDir("telewalk_plot_bad");
  auto r = runTelewalk("plot " + (dir / "none.mat").string() + " --out " + (dir / "figs").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;

  std::ofstream(dir / "text.mat") << "not a mat file\n";
  r = runTelewalk("plot " + (dir / "text.mat").string() + " --out " + (dir / "figs").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a MATLAB v5 .mat file"), std::string::npos) << r.err;

  makeSyntheticLog(dir / "nojoints.mat", "joints_measured");
  r = runTelewalk("plot " + (dir / "nojoints.mat").string() + " --out " + (dir / "figs").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("joints_measured"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "figs" / "joints.png"));
  fs::remove_all(dir);
}


TEST(PlotCommand, LogsWithBadTimeOrShortSignalsAreRefusedByPlotAndView) {
  // Issue 23: NaN or decreasing time and signals shorter than 't' were drawn or replayed.
  const fs::path dir = freshDir("telewalk_plot_bad_time");
  const std::pair<const char*, const char*> spoilt[] = {
      {"--nan-time", "expected finite times"}, {"--time-back", "expected times that never decrease"},
      {"--short com_measured", "'com_measured' has 299 rows, 't' has 300"}};
  for (const auto& [spoil, why] : spoilt) {
    makeSyntheticLog(dir / "bad.mat", "", spoil);
    auto r = runTelewalk("plot " + (dir / "bad.mat").string() + " --out " + (dir / "figs").string());
    EXPECT_EQ(r.exit_code, 2) << spoil << "\n" << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << spoil << "\n" << r.err;
    r = runTelewalk("view --replay " + (dir / "bad.mat").string() + " --port 0 --duration 0.1");
    EXPECT_EQ(r.exit_code, 2) << spoil << "\n" << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << spoil << "\n" << r.err;
  }
  // Issue 23 (fuzz target view_log): a base pose of 3 columns made `view --replay` read past the row.
  makeSyntheticLog(dir / "bad.mat", "", "--narrow true_base");
  auto narrow = runTelewalk("view --replay " + (dir / "bad.mat").string() + " --port 0 --duration 0.1");
  EXPECT_EQ(narrow.exit_code, 2) << narrow.err;
  EXPECT_NE(narrow.err.find("'true_base' has 3 columns, expected at least 6"), std::string::npos) << narrow.err;
  // An output folder that cannot be made: refused before the script runs.
  makeSyntheticLog(dir / "log.mat");
  const auto r = runTelewalk("plot " + (dir / "log.mat").string() + " --out /dev/null/figs");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  fs::remove_all(dir);
}
