// telewalk plot on the log of a real short walk (config/walk_short.toml): every expected PNG.
#include <fstream>
#include <iterator>
#include <string>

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
                          "assert d['operator_command'].shape == (d['t'].shape[0], 2)\n"
                          // The robot that ran: its TOML's path, text and the SHA-256 of TOML and URDF (hashlib's).
                          "import hashlib, os\n"
                          "toml = str(d['meta_robot_toml'][0])\n"
                          "assert os.path.isabs(toml) and toml.endswith('models/icub/robot.toml'), toml\n"
                          "sha = lambda p: hashlib.sha256(open(p, 'rb').read()).hexdigest()\n"
                          "assert str(d['meta_robot_toml_sha256'][0]) == sha(toml)\n"
                          "assert str(d['meta_robot_urdf_sha256'][0]) == sha(os.path.join(os.path.dirname(toml), 'icub.urdf'))\n"
                          "assert str(d['meta_robot_toml_text'][0]) == open(toml).read()\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + check.string() + " " + log.string()).c_str()), 0);
  // Another robot's description for this log: refused by plot and by the view, naming both robots.
  for (const std::string cmd : {"plot " + log.string() + " --out " + (dir / "figs2").string(),
                                "view --replay " + log.string() + " --port 0 --duration 0.1"}) {
    r = runTelewalk(cmd + " --robot " TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("written by robot 'icub-2.5-telewalk'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'ergocub-class-telewalk'"), std::string::npos) << r.err;
  }
  fs::remove_all(dir);
}

TEST(PlotCommandSlow, TheLogsRobotIsDrawnAndAnEditedOrMissingOneIsNotSilent) {
  const fs::path dir = freshDir("telewalk_plot_walk_robot");
  // A copy of the iCub's robot TOML (its URDF by absolute path) runs the walk: the log names the copy.
  std::ifstream in(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  std::string text(std::istreambuf_iterator<char>(in), {});
  const std::string urdf_key = "urdf = \"icub.urdf\"";
  ASSERT_NE(text.find(urdf_key), std::string::npos);
  text.replace(text.find(urdf_key), urdf_key.size(), "urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"");
  const fs::path robot = dir / "robot.toml", log = dir / "walk.mat";
  std::ofstream(robot) << text;
  auto r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --robot " + robot.string() +
                       " --log " + log.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = runTelewalk("plot " + log.string() + " --out " + (dir / "figs").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  // Edited after the run (same robot name): drawn, with a warning naming the file and both hashes.
  std::ofstream(robot, std::ios::app) << "# edited after the run\n";
  r = runTelewalk("plot " + log.string() + " --out " + (dir / "figs2").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + robot.string() + " changed since the run (SHA-256 "), std::string::npos) << r.err;
  // Gone: refused, with the fix (--robot).
  fs::remove(robot);
  r = runTelewalk("plot " + log.string() + " --out " + (dir / "figs3").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is not there any more: give --robot"), std::string::npos) << r.err;
  r = runTelewalk("plot " + log.string() + " --out " + (dir / "figs3").string() + " --robot " TELEWALK_SOURCE_DIR
                  "/models/icub/robot.toml");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  fs::remove_all(dir);
}
