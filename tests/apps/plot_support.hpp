#pragma once
// Helpers of the telewalk plot tests: the expected figures and their sizes, a PNG header reader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "cli_support.hpp"

namespace telewalk::testing {

namespace fs = std::filesystem;
using telewalk::testing::runTelewalk;

// Must match FIGURES in src/apps/plot/plot_log.py.
inline const std::map<std::string, std::pair<std::uint32_t, std::uint32_t>> kFigures = {
    {"hands_pose.png", {1400, 1200}}, {"com_dcm_zmp.png", {1400, 900}}, {"footsteps_top.png", {1000, 1000}},
    {"joints.png", {1600, 1300}},     {"solver_time.png", {1400, 700}}, {"hands_pose_F.png", {1400, 900}},
};

struct PngInfo {
  bool is_png = false;
  std::uint32_t width = 0, height = 0;
  std::uintmax_t bytes = 0;
};

inline std::uint32_t bigEndian(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

inline PngInfo readPng(const fs::path& path) {
  PngInfo info;
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  if (in.gcount() != 24) return info;
  const unsigned char magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  info.is_png = std::equal(magic, magic + 8, h) && std::string(reinterpret_cast<char*>(h + 12), 4) == "IHDR";
  info.width = bigEndian(h + 16);
  info.height = bigEndian(h + 20);
  info.bytes = fs::file_size(path);
  return info;
}

inline fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// `spoil`: "" (a good log), or plot_make_log.py's own options ("--nan-time", "--short NAME").
inline void makeSyntheticLog(const fs::path& out, const std::string& drop = "", const std::string& spoil = "") {
  const std::string cmd = "/usr/bin/python3 " TELEWALK_SOURCE_DIR "/tests/apps/plot_make_log.py " + out.string() +
                          (drop.empty() ? "" : " --drop " + drop) + (spoil.empty() ? "" : " " + spoil);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(fs::exists(out));
}

inline void expectFigures(const fs::path& dir) {
  for (const auto& [name, size] : kFigures) {
    SCOPED_TRACE(name);
    const fs::path p = dir / name;
    ASSERT_TRUE(fs::exists(p));
    const PngInfo png = readPng(p);
    EXPECT_TRUE(png.is_png);
    EXPECT_EQ(png.width, size.first);
    EXPECT_EQ(png.height, size.second);
    EXPECT_GT(png.bytes, 20000u);  // a drawn figure, not an empty canvas
  }
}


}  // namespace telewalk::testing
