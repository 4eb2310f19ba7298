// telewalk model check: the shipped robot prints its model; every bad input is one clear message
// naming the file (and line and key where known) with exit code 2.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <tuple>

#include "runtime/run_recorder.hpp"
#include "cli_support.hpp"
#include "../support/free_port.hpp"
#include "io/operator_link.hpp"
#include "io/config.hpp"
#include "io/json_reader.hpp"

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

// Issue 25: what the MuJoCo model became; a robot MuJoCo cannot compile is refused (exit 2) with MuJoCo's
// message at the robot TOML's urdf key; an unknown engine likewise.
TEST(CliModelCheck, MujocoReportAndRefusals) {
  auto r = runTelewalk("model check --mujoco " + kRobot);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mujoco mass  33.0600 kg (the URDF's 33.0600 kg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("8 sole spheres"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("26 joint motors"), std::string::npos) << r.out;
  r = runTelewalk("model check --json --mujoco " + kRobot);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(testing::isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"motors\":26"), std::string::npos) << r.out;
  // The head without mass: the model loads (Simbody gives it a token mass), MuJoCo refuses it.
  std::string urdf = testing::readAll(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf");
  const std::size_t link = urdf.find("<link name=\"head_link\">");
  const std::size_t i0 = urdf.find("<inertial>", link), i1 = urdf.find("</inertial>", link);
  urdf.erase(i0, i1 + 11 - i0);
  const auto bad_urdf = writeTemp("telewalk_cli_mujoco_massless.urdf", urdf);
  std::string toml = testing::readAll(kRobot);
  toml.replace(toml.find("urdf = \"icub.urdf\""), 18, "urdf = \"" + bad_urdf.string() + "\"");
  const auto bad_toml = writeTemp("telewalk_cli_mujoco_massless.toml", toml);
  r = runTelewalk("model check " + bad_toml.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = runTelewalk("model check --mujoco " + bad_toml.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("telewalk_cli_mujoco_massless.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robot.urdf"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mass and inertia of moving bodies must be larger than mjMINVAL"), std::string::npos) << r.err;
  r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --engine mujoco --robot " + bad_toml.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("mjMINVAL"), std::string::npos) << r.err;
  r = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --engine bullet");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("--engine"), std::string::npos) << r.err;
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

TEST(CliModelCheck, ReportsContactCoMHeightGroupsAndTasksOfBothRobots) {
  auto r = runTelewalk("model check " + kRobot);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"contact      declared ([contact] of the robot TOML)", "left  sole x [-0.0680, 0.1310]",
                        "right sole x [-0.0680, 0.1310] y [-0.0530, 0.0450]", "CoM height   0.51",
                        "legs       leg    servo 1500/15 posture 1/1", "tasks        hands on; neck on; torso on\n"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " in\n" << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  r = runTelewalk("model check " TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"contact      collision-boxes (collision boxes of 'l_foot_front', 'l_foot_rear', 'r_foot_front'",
                        "at z 0.0020 m in l_sole", "arms       arm    servo 510/5.1", "warning      placeholder effort limits",
                        "l_hand_palm"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " in\n" << r.out;
  r = runTelewalk("model check " TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml --config " TELEWALK_SOURCE_DIR
                  "/config/walk.toml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The soles scaled by [feet] zmp_box_ratio (0.35, 0.9) about their centre: 0.032 -+ 0.35 * 0.234 / 2.
  EXPECT_NE(r.out.find("left  ZMP box x [-0.0089, 0.0729] y [-0.0450, 0.0450] m (from --config)"), std::string::npos)
      << r.out;
  r = runTelewalk("model check --json " TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(testing::isJsonObject(r.out)) << r.out;
  for (const char* s : {"\"source\":\"collision-boxes\"", "\"com_height_m\":0.", "\"omega_radps\":", "\"joint_groups\":[",
                        "\"tasks\":{\"hands\":\"on\"", "\"warnings\":[\"placeholder"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " in\n" << r.out;
}

// Issue 29: model check's figures against sources read here, not strings copied from its own output:
// the mass summed over the URDF's <mass> tags, each controlled joint's limits from its <limit> tag,
// the sole rectangles from the robot TOML, the pendulum's omega = sqrt(g / h) of the height it reports.
TEST(CliModelCheck, JsonAgreesWithTheUrdfAndTheRobotTomlReadHere) {
  const auto r = runTelewalk("model check --json " + kRobot);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::FlatJson j = io::FlatJson::parse(r.out);
  const std::string urdf = testing::readAll(TELEWALK_SOURCE_DIR "/models/icub/icub.urdf");
  auto attribute = [](const std::string& tag, const std::string& name) {
    const auto at = tag.find(name + "=\"");
    return at == std::string::npos ? std::string() : tag.substr(at + name.size() + 2, tag.find('"', at + name.size() + 2) - at - name.size() - 2);
  };
  double urdf_mass = 0;
  int masses = 0;
  for (auto at = urdf.find("<mass "); at != std::string::npos; at = urdf.find("<mass ", at + 1)) {
    urdf_mass += std::stod(attribute(urdf.substr(at, urdf.find('>', at) - at), "value"));
    ++masses;
  }
  EXPECT_GT(masses, 20);
  EXPECT_NEAR(j.number("mass_kg", 0), urdf_mass, 1e-9 * urdf_mass);
  const auto robot = io::ConfigFile::load(kRobot);
  const auto controlled = robot.root().table("joints").getStringArray("controlled");
  ASSERT_EQ(j.arraySize("controlled_joints"), static_cast<int>(controlled.size()));
  EXPECT_EQ(j.number("dof", 0), static_cast<double>(controlled.size()));
  for (std::size_t k = 0; k < controlled.size(); ++k) {
    const std::string p = "controlled_joints[" + std::to_string(k) + "].";
    EXPECT_EQ(j.string(p + "name"), controlled[k]);
    const auto joint = urdf.find("<joint name=\"" + controlled[k] + "\"");
    ASSERT_NE(joint, std::string::npos) << controlled[k];
    const auto limit = urdf.find("<limit", joint);
    const std::string tag = urdf.substr(limit, urdf.find('>', limit) - limit);
    EXPECT_NEAR(j.number(p + "lower", 1e9), std::stod(attribute(tag, "lower")), 1e-12) << controlled[k];
    EXPECT_NEAR(j.number(p + "upper", 1e9), std::stod(attribute(tag, "upper")), 1e-12) << controlled[k];
  }
  const auto& contact = robot.root().table("contact");
  for (const char* side : {"left", "right"})
    for (const char* axis : {"x", "y"}) {
      const auto bounds = contact.getDoubleArray(std::string(side) + "_sole_" + axis);
      ASSERT_EQ(bounds.size(), 2u);
      const std::string p = std::string("contact.") + side + "_sole." + axis;
      EXPECT_DOUBLE_EQ(j.number(p + "[0]", 1e9), bounds[0]) << p;
      EXPECT_DOUBLE_EQ(j.number(p + "[1]", 1e9), bounds[1]) << p;
    }
  const double h = j.number("com_height_used_m", 0);
  EXPECT_GT(h, 0.4);  // the iCub's CoM above its soles at home: about half its 1.04 m (FACTS)
  EXPECT_LT(h, 0.6);
  EXPECT_NEAR(j.number("omega_radps", 0), std::sqrt(9.81 / h), 1e-9);
}

TEST(CliModelCheck, WarnsWhenTheConfigOverridesTheCoMHeight) {
  std::string walk = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  walk.replace(walk.find("gravity = 9.81"), 14, "gravity = 9.81\ncom_height = 0.60");
  walk.replace(walk.find("../models/icub/robot.toml"), 25, kRobot);
  const auto path = writeTemp("telewalk_cli_override.toml", walk);
  const auto r = runTelewalk("model check " + kRobot + " --config " + path.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("warning      [dcm] com_height = 0.600 m overrides the model's 0.51"), std::string::npos) << r.out;
  std::filesystem::remove(path);
}

TEST(RunConfig, RunSummaryCarriesTheRobotsAndTheOverridesWarnings) {
  // What `walk`, `robot` and `demo` print as "warning" lines: the robot's and the config's.
  std::string walk = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
  walk.replace(walk.find("gravity = 9.81"), 14, "gravity = 9.81\ncom_height = 0.513");
  const auto file = io::ConfigFile::parse(walk, TELEWALK_SOURCE_DIR "/config/override.toml");
  const auto cfg = runtime::SimulatedRobotConfig::load(file.root(), "", TELEWALK_SOURCE_DIR "/models/ergocub/robot.toml");
  EXPECT_EQ(cfg.robot.name, "ergocub-class-telewalk");
  EXPECT_DOUBLE_EQ(cfg.controller.layers.trajectory.dcm.com_height, 0.513);
  ASSERT_EQ(cfg.warnings.size(), 3u);
  EXPECT_NE(cfg.warnings[0].find("placeholder effort"), std::string::npos);
  EXPECT_NE(cfg.warnings[2].find("[dcm] com_height = 0.513 m overrides the model's 0.704 m"), std::string::npos)
      << cfg.warnings[2];
}

TEST(CliModelCheck, RobotDescriptionErrorsNameFileLineAndKey) {
  std::string no_contact = shippedWith("urdf = \"" TELEWALK_SOURCE_DIR "/models/icub/icub.urdf\"",
                                       "urdf = \"" TELEWALK_REALISTIC_URDF "\"");
  no_contact.erase(no_contact.find("[contact]"), no_contact.find("[joint_groups.legs]") - no_contact.find("[contact]"));
  const BadCase cases[] = {
      {"back_beyond_front", shippedWith("left_sole_x = [-0.068, 0.131]", "left_sole_x = [0.131, -0.068]"),
       ": key 'contact.left_sole_x': expected [back, front] with back < front"},
      {"no_sole_frame", shippedWith("left_sole = \"l_sole\"", "left_sole = \"l_foot_sole\""),
       ": key 'frames.left_sole': the URDF has no link (frame) named 'l_foot_sole'"},
      {"group_unknown_joint", shippedWith("\"r_knee\", \"r_ankle_pitch\", \"r_ankle_roll\"]", "\"r_kne\", \"r_ankle_pitch\", \"r_ankle_roll\"]"),
       ": key 'joint_groups.legs.joints': 'r_kne' is not a controlled joint"},
      {"no_contact_source", no_contact, ": key 'contact': missing: no contact source for the left foot"},
  };
  for (const auto& c : cases) {
    const auto path = writeTemp(std::string("telewalk_cli_robot_") + c.name + ".toml", c.text);
    const auto r = runTelewalk("model check " + path.string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    // file:line:column: key '...': message
    const auto at = r.err.find(path.string() + ":");
    ASSERT_NE(at, std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(r.err[at + path.string().size() + 1]))) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    // The walk command reports the same error for the same robot.
    const auto w = runTelewalk("walk --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --robot " + path.string());
    EXPECT_EQ(w.exit_code, 2) << c.name << ": " << w.err;
    EXPECT_NE(w.err.find(c.expect), std::string::npos) << c.name << ": " << w.err;
    std::filesystem::remove(path);
  }
}

TEST(CliWalk, RobotSpecificKeysInAWalkConfigAreErrors) {
  for (const auto& [table, line, key] :
       {std::tuple{"[feet]", "sole_x = [-0.068, 0.131]", "feet.sole_x"},
        std::tuple{"[feet]", "zmp_box_y = [-0.045, 0.05]", "feet.zmp_box_y"},
        std::tuple{"[sim]", "servo_kp = 300.0", "sim.servo_kp"},
        std::tuple{"[whole_body_qp]", "posture_by_joint = { hip = [1.0, 1.0] }", "whole_body_qp.posture_by_joint"}}) {
    std::string walk = testing::readAll(TELEWALK_SOURCE_DIR "/config/walk_short.toml");
    walk.replace(walk.find(table), std::string(table).size(), std::string(table) + "\n" + line);
    walk.replace(walk.find("../models/icub/robot.toml"), 25, kRobot);
    const auto path = writeTemp("telewalk_cli_walk_robot_key.toml", walk);
    const auto r = runTelewalk("walk --config " + path.string());
    EXPECT_EQ(r.exit_code, 2) << key << ": " << r.err;
    EXPECT_NE(r.err.find(std::string("key '") + key + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("robot TOML"), std::string::npos) << r.err;
    std::filesystem::remove(path);
  }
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

// Every command's --json prints one JSON object that python parses, run for real on a small input
// (issue 29: the old check grepped --help and left out campaign). walk and demo, the long ones, are
// checked by their own JSON tests (Walk.JsonSummaryFromTheCommandLine, the teleop tests).
TEST(CliUsage, EveryCommandPrintsJson) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_cli_json_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string teleop = TELEWALK_SOURCE_DIR "/config/teleop_short.toml";
  const std::string qp = TELEWALK_SOURCE_DIR "/../shared/qp/maros-meszaros-small/HS21.mat";
  const std::string port = std::to_string(testing::freeLoopbackPortPair());
  struct Case {
    std::string args;
    int exit_code;
    std::string key;  // a field the object must have
  };
  const std::vector<Case> cases = {
      {"model check --json " + kRobot, 0, "\"dof\""},
      {"keygen --out " + (dir / "k").string() + " --json", 0, "\"public_key\""},
      {"plant --serve tcp://127.0.0.1:" + port + " --config " + teleop + " --wait 0.3 --json", 3, "\"controller_seen\""},
      {"operator --config " + teleop + " --address tcp://127.0.0.1:" + port + " --duration 0.5 --json", 1, "\"published\""},
      {"qp solve " + qp + " --solver active-set --json", 0, "\"status\""},
      {"bench budget --config " TELEWALK_SOURCE_DIR "/config/walk_short.toml --solvers active-set --rates 100 --cores 2 "
       "--cycles 20 --unpaced --json", 0, "\"results\""},
      {"campaign --config " TELEWALK_SOURCE_DIR "/config/campaign_ci.toml --dir " + (dir / "c").string() +
       " --report-only --json", 0, "\"verdict\""},
  };
  for (const Case& c : cases) {
    const auto r = runTelewalk(c.args);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err;
    EXPECT_TRUE(testing::isJsonObject(r.out)) << c.args << ": not one JSON object\n" << r.out;
    EXPECT_NE(r.out.find(c.key), std::string::npos) << c.args << ": no " << c.key << "\n" << r.out;
  }
  std::filesystem::remove_all(dir);
}

// Issue 23: the view's e-stop during a scripted walk stops it (the run is then not completed), where
// it used to answer 200 and let the walk go on.
TEST(CliWalk, TheViewsEstopStopsAScriptedWalk) {
  const auto dir = std::filesystem::temp_directory_path() / ("telewalk_cli_estop_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string port = std::to_string(testing::freeLoopbackPortPair());
  // As a user would: the walk with its view, then the page's e-stop button (curl for the browser).
  // The view comes up within 20 s (polled; a sanitizer build starts slowly).
  std::ofstream(dir / "run.sh") << TELEWALK_BINARY_DIR "/bin/telewalk walk --config " TELEWALK_SOURCE_DIR
                                   "/config/walk_short.toml --timing ideal --view " << port << " --json > "
                                << (dir / "walk.json").string() << " 2>/dev/null & W=$!\n"
                                << "for i in $(seq 400); do curl -s -o /dev/null http://127.0.0.1:" << port
                                << "/info.json && break; sleep 0.05; done\n"
                                << "curl -s -X POST -d '{\"estop\":true}' http://127.0.0.1:" << port << "/estop > "
                                << (dir / "post.txt").string() << "\nwait $W\n";
  std::system(("bash " + (dir / "run.sh").string()).c_str());
  const std::string out = testing::readAll(dir / "walk.json");
  EXPECT_NE(testing::readAll(dir / "post.txt").find("true"), std::string::npos) << testing::readAll(dir / "post.txt");
  EXPECT_TRUE(testing::isJsonObject(out)) << out;
  EXPECT_NE(out.find("\"emergency_stopped\":true"), std::string::npos) << out;
  EXPECT_NE(out.find("\"scenario_completed\":false"), std::string::npos) << out;
  EXPECT_NE(out.find("\"fell\":false"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}

TEST(CliKeygen, WritesAPrivateKeyPairAndDoesNotOverwrite) {
  const auto p = std::filesystem::temp_directory_path() / ("telewalk_keys_" + std::to_string(::getpid()));
  std::filesystem::remove(p);
  auto r = runTelewalk("keygen --out " + p.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto keys = io::CurveKeys::load(p.string());  // two lines of 40 Z85 characters, else it throws
  EXPECT_NE(r.out.find(keys.public_key), std::string::npos) << r.out;
  EXPECT_EQ(std::filesystem::status(p).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  r = runTelewalk("keygen --out " + p.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(io::CurveKeys::load(p.string()).public_key, keys.public_key);  // untouched
  // The public key alone, as an authorized-keys file the other end loads.
  const auto pub = p.string() + ".pub";
  const io::AuthorizedKeys listed = io::AuthorizedKeys::load(pub);
  ASSERT_EQ(listed.keys.size(), 1u);
  EXPECT_TRUE(listed.contains(io::decodeCurvePublicKey(keys.public_key)));
  std::filesystem::remove(p);
  r = runTelewalk("keygen --out " + p.string());  // the .pub is still there: not overwritten either
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(".pub: exists"), std::string::npos) << r.err;
  std::filesystem::remove(pub);
}

TEST(CliUsage, UnknownCommandIsBadInput) {
  EXPECT_EQ(runTelewalk("no-such-command").exit_code, 2);
  EXPECT_EQ(runTelewalk("walk --config /nonexistent.toml").exit_code, 2);
}

}  // namespace
}  // namespace telewalk
