// telewalk model check: the shipped robot prints its model; every bad input is one clear message
// naming the file (and line and key where known) with exit code 2.
#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace telewalk {
namespace {

using testing::runTelewalk;

const std::string kRobot = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";

std::filesystem::path writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

std::string shippedWith(const std::string& from, const std::string& to) {
  std::string t = testing::readAll(kRobot);
  t.replace(t.find("urdf = \"icub.urdf\""), 18, "urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"");
  const auto pos = t.find(from);
  EXPECT_NE(pos, std::string::npos);
  return t.replace(pos, from.size(), to);
}

TEST(CliModelCheck, PrintsTheModel) {
  const auto r = runTelewalk("model check " + kRobot);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("icub-2.5-telewalk"), std::string::npos);
  EXPECT_NE(r.out.find("33.060 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("26 controlled joints"), std::string::npos);
  EXPECT_NE(r.out.find("l_sole"), std::string::npos);
}

TEST(CliModelCheck, Json) {
  const auto r = runTelewalk("model check --json " + kRobot);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(testing::isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"mass_kg\":33.06"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"dof\":26"), std::string::npos);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string expect;  // substring of stderr
};

TEST(CliModelCheck, BadInputsExitWithTwo) {
  const BadCase cases[] = {
      {"syntax", "[robot]\nname = \"x\"\nurdf = \n", ":3:"},
      {"wrong_type", shippedWith("name = \"icub-2.5-telewalk\"", "name = 1"), "key 'robot.name': expected a string"},
      {"unknown_joint", shippedWith("\"l_knee\",", "\"l_kneee\","), "joints.controlled"},
      {"unknown_frame", shippedWith("head = \"head\"", "head = \"helmet\""), "key 'frames.head'"},
      {"out_of_range", shippedWith("l_knee = -45.25", "l_knee = 30"), "key 'home_posture_deg.l_knee': expected a value in"},
      {"missing_urdf", shippedWith("models/icub/icub.urdf", "models/icub/nope.urdf"), "does not exist"},
  };
  for (const auto& c : cases) {
    const auto path = writeTemp(std::string("telewalk_cli_") + c.name + ".toml", c.text);
    const auto r = runTelewalk("model check " + path.string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(path.string()), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name;
    std::filesystem::remove(path);
  }
  const auto r = runTelewalk("model check /nonexistent/robot.toml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST(CliModelCheck, MalformedUrdfExitsWithTwo) {
  const auto urdf = writeTemp("telewalk_cli_bad.urdf", "<robot name='x'>\n<link name='a'>\n</robot>\n");
  std::string t = testing::readAll(kRobot);
  t.replace(t.find("urdf = \"icub.urdf\""), 18, "urdf = \"" + urdf.string() + "\"");
  const auto path = writeTemp("telewalk_cli_badurdf.toml", t);
  const auto r = runTelewalk("model check " + path.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("malformed XML"), std::string::npos) << r.err;
}

TEST(CliUsage, UnknownCommandIsBadInput) {
  EXPECT_EQ(runTelewalk("no-such-command").exit_code, 2);
  EXPECT_EQ(runTelewalk("walk --config /nonexistent.toml").exit_code, 2);
}

}  // namespace
}  // namespace telewalk
