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

