// telewalk plot on the log of a real short walk (config/walk_short.toml): every expected PNG.
#include <fstream>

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
  // The log explains itself: joint names, solver, version, conventions; foot orientation and the
  // operator's command (NaN in a scripted walk) as signals.
  const fs::path check = dir / "check.py";
  std::ofstream(check) << "import sys, scipy.io\n"
                          "d = scipy.io.loadmat(sys.argv[1])\n"
                          "names = str(d['meta_joint_names'][0]).split(',')\n"
                          "assert len(names) == d['joints_measured'].shape[1] == 26, names\n"
                          "assert names[0] == 'torso_pitch', names[0]\n"
                          "assert str(d['meta_solver'][0]) == 'active-set'\n"
                          "assert str(d['meta_telewalk_version'][0]).count('.') == 2\n"
                          "assert 'Rz(yaw) Ry(pitch) Rx(roll)' in str(d['meta_euler'][0])\n"
                          "assert str(d['meta_qp_status'][0]).startswith('0 solved, 1 infeasible')\n"
                          "assert d['left_foot_rpy_measured'].shape == (d['t'].shape[0], 3)\n"
                          "assert d['operator_command'].shape == (d['t'].shape[0], 2)\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + check.string() + " " + log.string()).c_str()), 0);
  fs::remove_all(dir);
}
