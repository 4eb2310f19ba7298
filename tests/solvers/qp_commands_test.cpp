// `telewalk qp solve` on a file, a folder, --json, and invalid input (exit code 2).
#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "solvers/maros_meszaros.hpp"
#include "tests/solvers/qp_generators.hpp"

namespace telewalk::apps {
void addQpCommands(CLI::App& app, int& exit_code);
}

namespace {

namespace fs = std::filesystem;

int run(std::vector<std::string> args, std::string* out) {
  CLI::App app{"telewalk"};
  int exit_code = -1;
  telewalk::apps::addQpCommands(app, exit_code);
  std::vector<const char*> argv{"telewalk"};
  for (auto& a : args) argv.push_back(a.c_str());
  ::testing::internal::CaptureStdout();
  try {
    app.parse(static_cast<int>(argv.size()), const_cast<char**>(argv.data()));
  } catch (const CLI::ParseError& e) {
    exit_code = 100 + app.exit(e);
  }
  *out = ::testing::internal::GetCapturedStdout();
  return exit_code;
}

fs::path makeFolder() {
  const fs::path dir = fs::temp_directory_path() / ("telewalk_qp_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::mt19937 rng(4);
  for (int i = 0; i < 3; ++i) {
    telewalk::qp::testing::KnownQpSpec spec;
    spec.n = 5 + i;
    const auto k = telewalk::qp::testing::makeKnownQp(rng, spec);
    telewalk::qp::writeMarosMeszaros((dir / ("p" + std::to_string(i) + ".mat")).string(), k.problem, 0.5);
  }
  return dir;
}

TEST(QpCommands, SolvesAFile) {
  const fs::path dir = makeFolder();
  std::string out;
  EXPECT_EQ(run({"qp", "solve", (dir / "p0.mat").string(), "--repeat", "3"}, &out), 0);
  EXPECT_NE(out.find("status:      solved"), std::string::npos) << out;
  EXPECT_NE(out.find("residuals:"), std::string::npos) << out;
  EXPECT_NE(out.find("solve time:"), std::string::npos) << out;
  EXPECT_EQ(run({"qp", "solve", (dir / "p1.mat").string(), "--solver", "ipopt", "--json"}, &out), 0);
  EXPECT_EQ(out.rfind("{\"file\": ", 0), 0u) << out;
  EXPECT_NE(out.find("\"status\": \"solved\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"solver\": \"ipopt\""), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(QpCommands, SolvesAFolderAsTableAndJsonLines) {
  const fs::path dir = makeFolder();
  std::string out;
  EXPECT_EQ(run({"qp", "solve", dir.string()}, &out), 0);
  EXPECT_NE(out.find("p0.mat"), std::string::npos) << out;
  EXPECT_NE(out.find("p2.mat"), std::string::npos) << out;
  EXPECT_NE(out.find("median_ms"), std::string::npos) << out;
  EXPECT_EQ(run({"qp", "solve", dir.string(), "--json"}, &out), 0);
  int lines = 0;
  for (char c : out) lines += c == '\n';
  EXPECT_EQ(lines, 3) << out;
  fs::remove_all(dir);
}

TEST(QpCommands, InvalidInputExitsWithTwo) {
  const fs::path dir = makeFolder();
  std::string out;
  const fs::path junk = dir / "junk.mat";
  std::ofstream(junk) << "not a mat file";
  EXPECT_EQ(run({"qp", "solve", junk.string()}, &out), 2);
  EXPECT_EQ(run({"qp", "solve", (dir / "nope.mat").string()}, &out), 2);
  EXPECT_EQ(run({"qp", "solve", dir.string()}, &out), 2);  // the folder holds one bad file
  EXPECT_NE(out.find("p1.mat"), std::string::npos) << "the good files are still solved";
  EXPECT_EQ(run({"qp", "solve", (dir / "p0.mat").string(), "--solver", "qpoases"}, &out), 2);
  fs::remove_all(dir);
}

}  // namespace
