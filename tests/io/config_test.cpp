// ConfigTable: values are type- and range-checked and every error names file, line, column and key.
#include <gtest/gtest.h>

#include "io/config.hpp"

namespace telewalk::io {
namespace {

ConfigFile parse(const std::string& text) { return ConfigFile::parse(text, "test.toml"); }

template <typename F>
ConfigError errorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("", 0, 0, "", "");
}

TEST(Config, ReadsCheckedValues) {
  const auto f = parse("a = 1.5\nb = 3\nc = true\nd = \"x\"\ne = [1, 2.5]\n[t]\nk = 2\n");
  const auto r = f.root();
  EXPECT_EQ(r.getDouble("a", Range::positive()), 1.5);
  EXPECT_EQ(r.getDouble("b"), 3.0);  // an integer is a number
  EXPECT_EQ(r.getInt("b"), 3);
  EXPECT_TRUE(r.getBool("c"));
  EXPECT_EQ(r.getString("d"), "x");
  EXPECT_EQ(r.getDoubleArray("e", 2), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(r.table("t").getInt("k"), 2);
  EXPECT_EQ(r.getDouble("missing", 7.0, Range::any()), 7.0);
}

TEST(Config, ErrorsNameFileLineAndKey) {
  const auto f = parse("a = -1.0\nb = \"no\"\n[t]\nk = 2\nzz = 1\n");
  const auto r = f.root();
  auto e = errorOf([&] { r.getDouble("a", Range::positive()); });
  EXPECT_EQ(e.file(), "test.toml");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.key(), "a");
  EXPECT_NE(std::string(e.what()).find("expected a value in (0, inf), got -1"), std::string::npos) << e.what();
  e = errorOf([&] { r.getDouble("b"); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("expected a number, got string"), std::string::npos);
  e = errorOf([&] { r.table("t").rejectUnknownKeys({"k"}); });
  EXPECT_EQ(e.key(), "t.zz");
  EXPECT_EQ(e.line(), 5);
  e = errorOf([&] { r.getString("nope"); });
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
  e = errorOf([&] { r.getChoice("b", {"yes", "maybe"}); });
  EXPECT_NE(std::string(e.what()).find("expected one of \"yes\", \"maybe\""), std::string::npos) << e.what();
  e = errorOf([&] { parse("y = 1\nx = [1, \n"); });
  EXPECT_GE(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("syntax"), std::string::npos);
  e = errorOf([&] { parse("x = nan\n").root().getDouble("x"); });
  EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos);
}

TEST(Config, InfinityIsRefusedWhateverTheRange) {
  // Issue 23: open-ended ranges let inf through (`com_kp = inf` crashed the QP).
  const auto f = parse("a = inf\nb = -inf\nc = [1.0, inf]\nd = +inf\n");
  const auto r = f.root();
  for (const char* key : {"a", "d"}) {
    for (const Range range : {Range::positive(), Range::nonNegative(), Range::atLeast(1.0), Range::any()}) {
      const auto e = errorOf([&] { r.getDouble(key, range); });
      EXPECT_EQ(e.key(), key);
      EXPECT_GT(e.line(), 0);
      EXPECT_NE(std::string(e.what()).find("expected a finite number"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(errorOf([&] { r.getDouble("b", Range::any()); }).key(), "b");
  EXPECT_EQ(errorOf([&] { r.getDouble("b", 1.0, Range::any()); }).key(), "b");
  EXPECT_EQ(errorOf([&] { r.getDoubleArray("c", 2, Range::positive()); }).key(), "c[1]");
}

TEST(Config, AnErrorWithoutAFileHasNoEmptyFilePrefix) {
  // "telewalk walk: : key 'plant.pushes.p.body'" named no file and began with an empty one.
  const ConfigError e("", 0, 0, "--timing", "expected ideal");
  EXPECT_EQ(std::string(e.what()), "key '--timing': expected ideal");
  EXPECT_EQ(std::string(ConfigError("f.toml", 3, 1, "k", "bad").what()), "f.toml:3:1: key 'k': bad");
}

}  // namespace
}  // namespace telewalk::io
