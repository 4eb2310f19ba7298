#pragma once
// Runs build/bin/telewalk with arguments and captures its exit code, stdout and stderr.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace telewalk::testing {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline CliResult runTelewalk(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  // The process id keeps tests that run the same command in parallel (ctest -j) from sharing files.
  const auto tag = std::to_string(std::hash<std::string>{}(args)) + "_" + std::to_string(::getpid());
  const auto out = dir / ("telewalk_cli_" + tag + ".out"), err = dir / ("telewalk_cli_" + tag + ".err");
  const std::string cmd = std::string(TELEWALK_BINARY_DIR "/bin/telewalk ") + args + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readAll(out);
  r.err = readAll(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

/// A fresh folder for the running test, named by `prefix`, the process id and the test's name (tests run
/// in parallel must not share it); created empty.
inline std::filesystem::path freshTestFolder(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (prefix + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// True if /usr/bin/python3 parses `json` as one JSON object.
inline bool isJsonObject(const std::string& json) {
  // Per process and call: tests that run in parallel (ctest -j) must not share the file.
  static int calls = 0;
  const auto p = std::filesystem::temp_directory_path() /
                 ("telewalk_cli_check_" + std::to_string(::getpid()) + "_" + std::to_string(++calls) + ".json");
  std::ofstream(p) << json;
  const std::string cmd = "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if isinstance(d, dict) else 1)' " + p.string();
  const int status = std::system(cmd.c_str());
  std::filesystem::remove(p);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace telewalk::testing
