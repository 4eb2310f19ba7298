// Issue 23, a property over the walk configuration's schema: every numeric key of config/walk.toml
// (plus the plant tables it leaves commented out: terrain, IMU, a push), set one at a time to NaN,
// +inf, -inf, 0, a negative number and 1e308 (integer keys: 0, a negative and INT64_MAX as integers),
// either is refused as bad input (what `walk` reports with exit 2: io::ConfigError,
// model::ModelError, std::invalid_argument) or runs, in the time-true simulation of walk.toml,
// cut to 0.1 s of scenario. Never a crash, a hang (each variant gets 30 s in its own process) or
// another exception (the exit 1 of a runtime failure where the input was at fault).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <toml++/toml.h>
#include <vector>

#include "io/config.hpp"
#include "model/robot_model.hpp"
#include "runtime/walk_run.hpp"

namespace telewalk::runtime {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// walk.toml with its robot by absolute path, a 0.1 s scenario, and the commented-out plant tables.
std::string baseConfig() {
  std::string text = readAll(TELEWALK_SOURCE_DIR "/config/walk.toml");
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) text.replace(at, a.size(), b);
  };
  replace("\"../models/icub/robot.toml\"", "\"" TELEWALK_SOURCE_DIR "/models/icub/robot.toml\"");
  replace("max_duration_s = 60.0", "max_duration_s = 0.1");
  replace("stand_s = 1.0\nsequence", "stand_s = 0.05\nsequence");
  text +=
      "\n[plant.terrain]\nslope_deg = 1.0\nslope_direction_deg = 0.0\nslope_start_m = 0.1\nfriction_coefficient = 0.9\n"
      "[plant.imu]\nrate_hz = 100.0\n"
      "[plant.pushes.p]\ntime_s = 0.06\nimpulse_ns = 1.0\nduration_s = 0.02\ndirection_deg = 90.0\n";
  return text;
}

// Each numeric leaf as a path of keys and array indices.
struct Leaf {
  std::vector<std::string> path;  // "[3]" for an array index
  bool integer = false;
  double value = 0;
  std::string name() const {
    std::string n;
    for (const auto& p : path) n += (n.empty() || p[0] == '[' ? "" : ".") + p;
    return n;
  }
};

void collect(const toml::node& node, std::vector<std::string>& path, std::vector<Leaf>& out) {
  if (const auto* t = node.as_table()) {
    for (const auto& [k, v] : *t) {
      path.emplace_back(k.str());
      collect(v, path, out);
      path.pop_back();
    }
  } else if (const auto* a = node.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      std::string index = "[";  // (not "[" + ...: GCC 12 warns a false -Wrestrict on it)
      index += std::to_string(i);
      index += ']';
      path.push_back(index);
      collect(*a->get(i), path, out);
      path.pop_back();
    }
  } else if (const auto* i = node.as_integer()) {
    out.push_back({path, true, static_cast<double>(i->get())});
  } else if (const auto* f = node.as_floating_point()) {
    out.push_back({path, false, f->get()});
  }
}

// Replaces the leaf at `path` (under `node`) by `value` (a toml::value<double> or <int64_t>).
template <typename V>
void set(toml::node& node, const std::vector<std::string>& path, std::size_t depth, V value) {
  const std::string& key = path[depth];
  const bool last = depth + 1 == path.size();
  if (auto* t = node.as_table()) {
    if (last) t->insert_or_assign(key, value);
    else set(*t->get(key), path, depth + 1, value);
  } else if (auto* a = node.as_array()) {
    const std::size_t i = std::stoul(key.substr(1));
    if (last) a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(i), value);
    else set(*a->get(i), path, depth + 1, value);
  }
}

enum class Outcome { Ran, Refused, OtherException, Crash, Hang };

// Runs the walk of `config` in a child process: its exit says how it ended.
Outcome runVariant(const fs::path& config, const fs::path& err, std::string& detail) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    ::close(1);
    ::open("/dev/null", O_WRONLY);
    WalkRunOptions o;
    o.config = config;
    try {
      (void)runWalk(o);
      ::_exit(0);
    } catch (const io::ConfigError& e) {
      fprintf(stderr, "%s\n", e.what());
      ::_exit(2);
    } catch (const model::ModelError& e) {
      fprintf(stderr, "%s\n", e.what());
      ::_exit(2);
    } catch (const std::invalid_argument& e) {
      fprintf(stderr, "%s\n", e.what());
      ::_exit(2);
    } catch (const std::exception& e) {
      fprintf(stderr, "%s\n", e.what());
      ::_exit(3);
    }
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return Outcome::Hang;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  detail = readAll(err);
  if (WIFSIGNALED(status)) return Outcome::Crash;
  const int code = WEXITSTATUS(status);
  return code == 0 ? Outcome::Ran : code == 2 ? Outcome::Refused : Outcome::OtherException;
}

TEST(ConfigSchemaProperty, EveryNumericKeyAtEveryExtremeIsRefusedOrRuns) {
  const fs::path dir = fs::temp_directory_path() / ("telewalk_schema_property_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const toml::table base = toml::parse(baseConfig());
  std::vector<Leaf> leaves;
  std::vector<std::string> path;
  collect(base, path, leaves);
  ASSERT_GT(leaves.size(), 100u);
  {  // the base itself runs: a variant's refusal is then the variant's
    std::ofstream(dir / "base.toml") << base;
    std::string detail;
    ASSERT_EQ(runVariant(dir / "base.toml", dir / "base.err", detail), Outcome::Ran) << detail;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  int ran = 0, refused = 0;
  std::vector<std::string> failures;
  for (const Leaf& leaf : leaves) {
    const double negative = leaf.value != 0 ? -std::abs(leaf.value) : -1.0;
    struct Try {
      std::string label;
      bool integer;
      double d;
      std::int64_t i;
    };
    std::vector<Try> tries = {{"nan", false, nan, 0}, {"inf", false, inf, 0}, {"-inf", false, -inf, 0}};
    if (leaf.integer)
      tries.insert(tries.end(), {{"0", true, 0, 0}, {"negative", true, 0, static_cast<std::int64_t>(negative)},
                                 {"INT64_MAX", true, 0, std::numeric_limits<std::int64_t>::max()}});
    else
      tries.insert(tries.end(), {{"0", false, 0.0, 0}, {"negative", false, negative, 0}, {"1e308", false, 1e308, 0}});
    for (const Try& t : tries) {
      toml::table variant = base;
      if (t.integer) set(variant, leaf.path, 0, toml::value<std::int64_t>(t.i));
      else set(variant, leaf.path, 0, toml::value<double>(t.d));
      const fs::path file = dir / "variant.toml";
      std::ofstream(file) << variant;
      std::string detail;
      const Outcome o = runVariant(file, dir / "variant.err", detail);
      const std::string what = leaf.name() + " = " + t.label;
      if (o == Outcome::Ran) ++ran;
      else if (o == Outcome::Refused) ++refused;
      else
        failures.push_back(what + ": " +
                           (o == Outcome::Crash ? "crash" : o == Outcome::Hang ? "hang (> 30 s)" : "exception") + ": " +
                           detail.substr(0, 200));
    }
  }
  for (const auto& f : failures) ADD_FAILURE() << f;
  std::printf("schema property: %zu numeric keys, %d variants ran, %d refused, %zu failed\n", leaves.size(), ran,
              refused, failures.size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace telewalk::runtime
