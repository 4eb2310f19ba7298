// telewalk view --replay in real headless Chromium (Debian chromium, software WebGL): the page loads
// the URDF, animates every controlled joint from the event stream (bounded by ?frames=N so that
// Chromium returns) and draws something (the screenshot is not blank).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using telewalk::testing::readAll;
using telewalk::testing::runTelewalk;

namespace {

const std::string kChromium =
    "chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
    "--disable-background-networking --disable-component-update --window-size=1024,768 "
    "--virtual-time-budget=15000";

int countLinks(const fs::path& urdf) {
  const std::string text = readAll(urdf);
  int n = 0;
  for (std::size_t p = text.find("<link "); p != std::string::npos; p = text.find("<link ", p + 1)) ++n;
  return n;
}

class ViewReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("telewalk_view_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string make = "/usr/bin/python3 " TELEWALK_SOURCE_DIR "/tests/apps/plot_make_log.py " + (dir_ / "log.mat").string();
    ASSERT_EQ(std::system(make.c_str()), 0);
    const std::string start = "sh -c 'echo $$ > " + (dir_ / "pid").string() + "; exec " TELEWALK_BINARY_DIR
                              "/bin/telewalk view --replay " + (dir_ / "log.mat").string() +
                              " --port 0 --duration 120' > " + (dir_ / "server.out").string() + " 2>&1 &";
    ASSERT_EQ(std::system(start.c_str()), 0);
    const std::regex url(R"(http://127\.0\.0\.1:([0-9]+)/)");
    for (int i = 0; i < 100 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::smatch m;
      const std::string out = readAll(dir_ / "server.out");
      if (std::regex_search(out, m, url)) port_ = std::stoi(m[1]);
    }
    ASSERT_GT(port_, 0) << readAll(dir_ / "server.out");
    pid_ = std::stoi(readAll(dir_ / "pid"));
  }
  void TearDown() override {
    if (pid_ > 0) ::kill(pid_, SIGTERM);
    fs::remove_all(dir_);
  }
  /// Runs headless Chromium on the page with a fresh profile; returns its exit code.
  int chromium(const std::string& what, const std::string& query, const fs::path& out) {
    const fs::path profile = dir_ / ("profile_" + std::to_string(++runs_));
    fs::create_directories(profile);
    const std::string cmd = "timeout 90 " + kChromium + " --user-data-dir=" + profile.string() + " " + what +
                            " 'http://127.0.0.1:" + std::to_string(port_) + "/" + query + "' > " + out.string() +
                            " 2> " + (dir_ / "chromium.err").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path dir_;
  int port_ = 0, pid_ = 0, runs_ = 0;
};

}  // namespace

TEST_F(ViewReplay, PageLoadsTheUrdfAndAnimatesEveryJoint) {
  const fs::path dom = dir_ / "dom.html";
  ASSERT_EQ(chromium("--dump-dom", "?frames=30", dom), 0) << readAll(dir_ / "chromium.err");
  const std::string html = readAll(dom);
  const int links = countLinks(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf");
  ASSERT_GT(links, 20);
  // support=N: the most corners of the support polygon drawn in one frame (at least the 4 of one sole;
  // a buffer sized for the first frame's polygon could not draw a larger one later).
  const std::regex status("<pre id=\"status\">links=" + std::to_string(links) + " joints=26 frames=30 support=([0-9]+) loops=0 done</pre>");
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(html, sm, status)) << html.substr(0, 4000);
  EXPECT_GE(std::stoi(sm[1]), 4) << sm[0];
  EXPECT_NE(html.find("<title>telewalk view: links="), std::string::npos);
  EXPECT_NE(html.find("stopped after 30 frames"), std::string::npos);  // its own timeline (/replay)
}

TEST_F(ViewReplay, TheReplayLoopsAtItsEnd) {
  // Issue 28: a replay stopped at its end although `view --help` says it loops. The log is 3 s: the page
  // applies at most one frame per 20 ms tick of its clock, so 200 frames take more than one pass.
  const fs::path dom = dir_ / "dom_loop.html";
  ASSERT_EQ(chromium("--dump-dom", "?frames=200", dom), 0) << readAll(dir_ / "chromium.err");
  const std::string html = readAll(dom);
  const std::regex status("frames=200 support=[0-9]+ loops=([0-9]+) done");
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(html, sm, status)) << html.substr(0, 4000);
  EXPECT_GE(std::stoi(sm[1]), 1) << sm[0];
}

TEST_F(ViewReplay, ScreenshotShowsTheRobot) {
  const fs::path shot = dir_ / "shot.png";
  ASSERT_EQ(chromium("--screenshot=" + shot.string(), "?frames=20", dir_ / "shot.log"), 0) << readAll(dir_ / "chromium.err");
  ASSERT_TRUE(fs::exists(shot));
  // Not blank: many colours, and a good share of the pixels right of the panel (the 3D scene) away
  // from the background colour (bottom-right corner).
  const std::string check = dir_ / "check.py";
  std::ofstream(check) << "import sys\n"
                          "from PIL import Image\n"
                          "im = Image.open(sys.argv[1]).convert('RGB')\n"
                          "w, h = im.size\n"
                          "bg = im.getpixel((w - 1, h - 1))\n"
                          "px = [im.getpixel((x, y)) for y in range(0, h, 2) for x in range(300, w, 2)]  # right of the panel\n"
                          "far = sum(1 for p in px if sum(abs(a - b) for a, b in zip(p, bg)) > 60)\n"
                          "colours = len(set(px))\n"
                          "print(w, h, colours, far / len(px))\n"
                          "sys.exit(0 if (w, h) == (1024, 768) and colours > 200 and far / len(px) > 0.03 else 1)\n";
  const std::string cmd = "/usr/bin/python3 " + check + " " + shot.string() + " > " + (dir_ / "check.out").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << readAll(dir_ / "check.out");
}

TEST(ViewCommand, MissingLogIsBadInput) {
  const auto r = runTelewalk("view --replay /nonexistent/telewalk_log.mat --port 0 --duration 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
}
