// Bad URDF input (issue 13): every case is a ModelError naming the file, the line of the element and
// what is accepted, never a crash, a hang or a silently changed model. Inputs are generated here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "io/config.hpp"
#include "model/robot_description.hpp"
#include "model/robot_model.hpp"
#include "model/urdf_checks.hpp"

namespace telewalk::model {
namespace {

namespace fs = std::filesystem;

const char* kInertial =
    "<inertial><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><mass value=\"2\"/>"
    "<inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.01\"/></inertial>";

// A two-link robot; `link1` replaces the inner XML of the second link, `joint` the joint's inner XML
// after its parent and child.
std::string robot(const std::string& link1 = kInertial,
                  const std::string& joint = "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
                  const std::string& type = "revolute") {
  return std::string("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n<link name=\"base\">") + kInertial +
         "</link>\n<link name=\"link1\">\n" + link1 + "\n</link>\n<joint name=\"j1\" type=\"" + type +
         "\">\n<parent link=\"base\"/><child link=\"link1\"/>\n" + joint + "\n</joint>\n</robot>\n";
}

// Expects a ModelError whose message contains every one of `parts`.
void expectError(const std::string& xml, std::initializer_list<std::string> parts, const ModelOptions& o = {}) {
  try {
    RobotModel::fromUrdfString(xml, o, "test.urdf");
    FAIL() << "expected a ModelError containing " << *parts.begin();
  } catch (const ModelError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " / " << p;
  }
}

TEST(UrdfValidation, TheGoodRobotLoads) {
  const RobotModel m = RobotModel::fromUrdfString(robot(), {}, "test.urdf");
  EXPECT_EQ(m.nJoints(), 1);
  EXPECT_DOUBLE_EQ(m.totalMass(), 4.0);
}

TEST(UrdfValidation, LongFixedChainLoadsWithoutRecursion) {
  // 20 000 fixed links (10 000 overflowed the stack of the recursive builder); the last one movable.
  const int n = 20000;
  std::string x = "<robot name=\"chain\">\n";
  for (int i = 0; i <= n; ++i) x += "<link name=\"l" + std::to_string(i) + "\">" + kInertial + "</link>\n";
  for (int i = 1; i <= n; ++i)
    x += "<joint name=\"j" + std::to_string(i) + "\" type=\"" + (i == n ? "revolute" : "fixed") + "\"><parent link=\"l" +
         std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) +
         "\"/><origin xyz=\"0 0 0.001\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  x += "</robot>\n";
  const RobotModel m = RobotModel::fromUrdfString(x, {}, "chain.urdf");
  EXPECT_EQ(m.nFrames(), n + 1);
  EXPECT_EQ(m.nBodies(), 2);
  EXPECT_NEAR(m.totalMass(), 2.0 * (n + 1), 1e-6);
  // Depth-first order is kept: frame k is link k, and the last link starts the moving body.
  EXPECT_EQ(m.frame(n).name, "l" + std::to_string(n));
  EXPECT_EQ(m.frame(n).body, 1);
  EXPECT_EQ(m.frame(n - 1).body, 0);
}

TEST(UrdfValidation, DeepXmlNestingIsRefusedBeforeParsing) {
  const int depth = 60000;  // TinyXML's recursive parser overflowed at 50 000
  std::string x = "<robot name=\"deep\">\n";
  for (int i = 0; i < depth; ++i) x += "<a>";
  for (int i = 0; i < depth; ++i) x += "</a>";
  x += "\n</robot>\n";
  expectError(x, {"test.urdf:2:", "nested more than 1000 deep"});
}

TEST(UrdfValidation, BadNumbersInsideInertialAreErrorsWithTheirLine) {
  // Each used to make the link's <inertial> vanish silently (a lighter robot).
  for (const std::string mass : {"nan", "inf", "heavy", "1e308", "0", "-1"}) {
    SCOPED_TRACE(mass);
    expectError(robot("<inertial><mass value=\"" + mass +
                      "\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                {"test.urdf:5:", "link 'link1'", "mass"});
  }
  expectError(robot("<inertial><origin xyz=\"-0/06 0 0\"/><mass value=\"1\"/>"
                    "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
              {"test.urdf:5:", "link 'link1'", "'-0/06' is not a number"});
  expectError(robot("<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"nan\" iyz=\"0\" izz=\"1\"/></inertial>"),
              {"test.urdf:5:", "iyy", "not a finite number"});
  // The accepted range is named.
  expectError(robot("<inertial><mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
              {"outside (0, 10000] kg"});
}

TEST(UrdfValidation, InertiaMustBePositiveDefiniteAndPhysical) {
  auto inertia = [](const std::string& attrs) {
    return robot("<inertial><mass value=\"1\"/><inertia " + attrs + "/></inertial>");
  };
  expectError(inertia("ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"-1\" iyz=\"0\" izz=\"1\""), {"test.urdf:5:", "not positive definite"});
  expectError(inertia("ixx=\"1\" ixy=\"2\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\""), {"not positive definite"});
  expectError(inertia("ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"0\""), {"not positive definite"});
  expectError(inertia("ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\""), {"test.urdf:5:", "triangle inequality"});
  // A thin rod (moments 1, 1, ~0) is physical.
  EXPECT_NO_THROW(RobotModel::fromUrdfString(inertia("ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1e-6\""), {}, "t"));
}

TEST(UrdfValidation, ARobotWithoutMassIsRefused) {
  std::string x = robot("");
  x.replace(x.find(kInertial), std::string(kInertial).size(), "");
  expectError(x, {"no link has an <inertial> with mass"});
}

TEST(UrdfValidation, LimitsAndSizesAreChecked) {
  expectError(robot(kInertial, "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"-2\"/>"),
              {"test.urdf:9:", "joint 'j1'", "velocity limit -2 is negative"});
  expectError(robot(kInertial, "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"-10\" velocity=\"2\"/>"),
              {"joint 'j1'", "effort limit"});
  // A locked (not controlled) joint with lower > upper.
  ModelOptions locked;
  locked.locked_joint_positions["j1"] = 0.0;
  locked.controlled_joints = {};
  expectError(robot(kInertial, "<axis xyz=\"0 0 1\"/><limit lower=\"1\" upper=\"-1\" effort=\"10\" velocity=\"2\"/>"),
              {"test.urdf:9:", "joint 'j1'", "lower limit 1 > upper limit -1"}, locked);
  expectError(robot(std::string(kInertial) + "<collision><geometry><box size=\"0.1 -0.2 0.1\"/></geometry></collision>"),
              {"test.urdf:5:", "link 'link1'", "<box size>: -0.2 m is outside (0, 1000] m"});
  expectError(robot(std::string(kInertial) + "<collision><geometry><sphere radius=\"0\"/></geometry></collision>"),
              {"link 'link1'", "radius"});
  expectError(robot(kInertial, "<origin xyz=\"0 0 0\" rpy=\"1e300 0 0\"/><axis xyz=\"0 0 1\"/>"),
              {"test.urdf:9:", "joint 'j1'", "1e+300 rad is outside [-2 pi, 2 pi]"});
  expectError(robot(kInertial, "<origin xyz=\"1e300 0 0\"/><axis xyz=\"0 0 1\"/>"), {"joint 'j1'", "<origin xyz>"});
}

TEST(UrdfValidation, ModelErrorsNameTheLineOfTheJoint) {
  expectError(robot(kInertial, "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>"),
              {"test.urdf:7: joint 'j1' has a zero axis"});
  ModelOptions o;
  o.controlled_joints = {"j1"};
  expectError(robot(kInertial, "", "fixed"), {"test.urdf:7: controlled joint 'j1' is a fixed joint"}, o);
}

TEST(UrdfValidation, JointsMustFormATree) {
  // A link that is its own parent made urdfdom leak (found by fuzz_robot_loader).
  std::string self = robot();
  self.replace(self.find("<child link=\"link1\"/>"), 21, "<child link=\"base\"/>");
  expectError(self, {"test.urdf:7:", "joint 'j1': link 'base' is its own parent"});
  std::string cycle = robot();
  cycle.insert(cycle.find("</robot>"), "<joint name=\"back\" type=\"fixed\"><parent link=\"link1\"/><child link=\"base\"/></joint>\n");
  expectError(cycle, {"cycle of joints"});
  std::string twice = robot();
  twice.insert(twice.find("</robot>"), "<joint name=\"again\" type=\"fixed\"><parent link=\"base\"/><child link=\"link1\"/></joint>\n");
  expectError(twice, {"joint 'again': link 'link1' is already the child of another joint"});
  std::string missing = robot();
  missing.replace(missing.find("<child link=\"link1\"/>"), 21, "<child link=\"nope\"/>");
  expectError(missing, {"test.urdf:8:", "<child> names no link: 'nope'"});
  std::string dup = robot();
  dup.insert(dup.find("<joint"), "<link name=\"link1\"/>\n");
  expectError(dup, {"link 'link1' is defined twice (first at line 4)"});
}

TEST(UrdfValidation, TextProblems) {
  std::string nul = robot();
  nul[nul.find("<link name=\"link1\">") + 3] = '\0';
  expectError(nul, {"test.urdf:4:4", "NUL byte"});
  expectError("", {"test.urdf", "empty"});
  expectError("  \n", {"empty"});
  // Comments and quoted '>' do not fool the depth count.
  std::string x = robot();
  x.insert(x.find("<link"), "<!-- <a><a><a> --><![CDATA[<b><b>]]>");
  EXPECT_NO_THROW(RobotModel::fromUrdfString(x, {}, "t"));
}

class UrdfFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("telewalk_urdf_validation_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(UrdfFileTest, OnlyRegularFilesOfBoundedSizeAreRead) {
  auto expectFileError = [](const fs::path& p, const std::string& what) {
    try {
      RobotModel::fromUrdfFile(p);
      FAIL() << p;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectFileError(dir_, "is a folder");
  expectFileError("/dev/zero", "not a regular file");
  expectFileError(dir_ / "absent.urdf", "no such file");
  const fs::path big = dir_ / "big.urdf";
  std::ofstream(big) << robot();
  fs::resize_file(big, UrdfLimits::kMaxFileBytes + 1);  // sparse: no disk used
  expectFileError(big, "larger than the 16 MiB");
}

TEST_F(UrdfFileTest, RobotTomlReportsUrdfProblemsAtItsKey) {
  // urdf = "" names the TOML's folder; a URDF problem is reported at robot.urdf with both locations.
  const fs::path shipped = TELEWALK_SOURCE_DIR "/models/icub/robot.toml";
  std::ifstream in(shipped);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto a = text.find("urdf = \""), b = text.find('"', a + 8);
  auto load = [&](const std::string& urdf) -> std::string {
    const fs::path toml = dir_ / "robot.toml";
    std::ofstream(toml) << std::string(text).replace(a, b - a + 1, "urdf = \"" + urdf + "\"");
    try {
      RobotDescription::load(toml);
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), "robot.urdf") << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error for urdf = " << urdf;
    return {};
  };
  EXPECT_NE(load("").find("is a folder"), std::string::npos);
  std::ofstream(dir_ / "massless.urdf") << robot("<inertial><mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>");
  const std::string msg = load("massless.urdf");
  EXPECT_NE(msg.find("massless.urdf:5:"), std::string::npos) << msg;
}

}  // namespace
}  // namespace telewalk::model
