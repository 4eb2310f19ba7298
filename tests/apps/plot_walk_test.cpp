// telewalk plot on the log of a real short walk (config/walk_short.toml): every expected PNG.
#include "plot_support.hpp"

using namespace telewalk::testing;

TEST(PlotCommandSlow, PlotsTheLogOfAShortWalk) {
  const fs::path dir = freshDir("telewalk_plot_walk");
  const fs::path log = dir / "walk.mat";
  auto r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --log " + log.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = runTelewalk("plot " + log.string() + " --out " + (dir / "figs").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectFigures(dir / "figs");
  fs::remove_all(dir);
}
