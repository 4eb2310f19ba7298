// The campaign file's own tables, without the walks they configure (the fuzz target reads these).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "io/config.hpp"
#include "runtime/campaign.hpp"
#include "solvers/registry.hpp"

namespace telewalk::runtime::campaign {

bool isSafeName(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
  });
}

std::string firstRepeated(const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (names[i] == names[k]) return names[i];
  return {};
}

std::string rateLabel(double rate_hz) { return fmt::format("{:g}", rate_hz); }

fs::path timingProfileFor(const CampaignSpec& spec, const std::string& solver, double rate_hz) {
  std::string p = spec.timing_profile.string();
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{solver}", solver}, {"{rate}", rateLabel(rate_hz)}})
    for (std::size_t at = p.find(key); at != std::string::npos; at = p.find(key, at + value.size()))
      p.replace(at, key.size(), value);
  return p;
}

void readCampaignTable(const io::ConfigTable& c, CampaignSpec& spec) {
  using io::Range;
  c.rejectUnknownKeys({"solvers", "engines", "whole_body_modes", "seeds", "timeout_s", "success_final_error_m", "max_deadline_miss_ratio", "rates_hz", "timing", "deadline_policy",
                       "cpu_scale", "timing_profile", "constant_cycle_time_s"});
  spec.solvers = c.getStringArray("solvers");
  const auto known = qp::registeredSolvers();
  for (const auto& s : spec.solvers)
    if (std::find(known.begin(), known.end(), s) == known.end())
      c.fail("solvers", fmt::format("unknown solver '{}'; registered: {}", s, fmt::join(known, ", ")));
  if (spec.solvers.empty()) c.fail("solvers", "expected at least one solver");
  if (const std::string twice = firstRepeated(spec.solvers); !twice.empty())
    c.fail("solvers", fmt::format("solver {} listed twice (its jobs would run twice into the same files)", twice));
  if (c.has("engines")) {
    spec.engines = c.getStringArray("engines");
    if (spec.engines.empty()) c.fail("engines", "expected at least one engine");
    for (std::size_t i = 0; i < spec.engines.size(); ++i) {
      if (spec.engines[i] != "simbody" && spec.engines[i] != "mujoco")
        c.fail("engines", fmt::format("unknown engine '{}': expected simbody or mujoco", spec.engines[i]));
      for (std::size_t k = 0; k < i; ++k)
        if (spec.engines[i] == spec.engines[k]) c.fail("engines", fmt::format("engine {} listed twice", spec.engines[i]));
    }
  }
  if (c.has("whole_body_modes")) {
    spec.whole_body_modes = c.getStringArray("whole_body_modes");
    if (spec.whole_body_modes.empty()) c.fail("whole_body_modes", "expected at least one whole-body mode");
    for (std::size_t i = 0; i < spec.whole_body_modes.size(); ++i) {
      const std::string& m = spec.whole_body_modes[i];
      if (m != "velocity" && m != "torque")
        c.fail("whole_body_modes", fmt::format("unknown whole-body mode '{}': expected velocity or torque", m));
      for (std::size_t k = 0; k < i; ++k)
        if (m == spec.whole_body_modes[k]) c.fail("whole_body_modes", fmt::format("mode {} listed twice", m));
    }
  }
  for (double s : c.getDoubleArray("seeds", -1, Range{0, 9.0e15})) {
    if (s != std::floor(s)) c.fail("seeds", fmt::format("expected whole numbers, got {}", s));
    spec.seeds.push_back(static_cast<std::int64_t>(s));
  }
  if (spec.seeds.empty()) c.fail("seeds", "expected at least one seed");
  for (std::size_t i = 0; i < spec.seeds.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (spec.seeds[i] == spec.seeds[k])
        c.fail("seeds", fmt::format("seed {} listed twice (its jobs would run twice into the same files)", spec.seeds[i]));
  spec.timeout_s = c.getDouble("timeout_s", spec.timeout_s, Range{1, 86400});
  spec.success_final_error_m = c.getDouble("success_final_error_m", spec.success_final_error_m, Range{0, 10});
  spec.max_deadline_miss_ratio = c.getDouble("max_deadline_miss_ratio", spec.max_deadline_miss_ratio, Range{0, 1});
  // [walking] control_period_s accepts [1e-4, 0.1] s: rates of 10 Hz to 10 kHz.
  if (c.has("rates_hz")) {
    spec.rates_hz = c.getDoubleArray("rates_hz", -1, Range{10, 10000});
    if (spec.rates_hz.empty()) c.fail("rates_hz", "expected at least one rate");
    for (std::size_t i = 0; i < spec.rates_hz.size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if (rateLabel(spec.rates_hz[i]) == rateLabel(spec.rates_hz[k]))
          c.fail("rates_hz", fmt::format("rate {} Hz listed twice", rateLabel(spec.rates_hz[i])));
  }
  spec.timing = c.getChoice("timing", spec.timing, {"ideal", "measured", "profile"});
  if (c.has("deadline_policy")) spec.deadline_policy = c.getChoice("deadline_policy", {"hold", "skip-next"});
  if (c.has("cpu_scale")) spec.cpu_scale = c.getDouble("cpu_scale", 1.0, Range{0.01, 100});
  if (c.has("timing_profile")) {
    // A file, or a pattern with {solver} and {rate} (e.g. "profiles/cycle-{solver}-{rate}hz.toml", as
    // `bench budget --write-profile profiles/cycle.toml` names them): each job replays its own solver's
    // profile at its rate. Every file the campaign will use must exist now.
    const std::string pattern = c.getString("timing_profile");
    if (pattern.find('{') == std::string::npos) {
      spec.timing_profile = fs::absolute(c.getFilePath("timing_profile")).lexically_normal();
    } else {
      spec.timing_profile = fs::absolute(c.getPath("timing_profile")).lexically_normal();
      for (const std::string& solver : spec.solvers)
        for (double rate : spec.rates_hz) {
          const fs::path p = timingProfileFor(spec, solver, rate);
          if (p.string().find('{') != std::string::npos)
            c.fail("timing_profile", "only {solver} and {rate} may be substituted");
          if (!fs::is_regular_file(p))
            c.fail("timing_profile", fmt::format("no profile for {} at {} Hz: '{}' (write it with `telewalk bench "
                                                 "budget --solvers {} --rates {} --write-profile FILE`)",
                                                 solver, rateLabel(rate), p.string(), solver, rateLabel(rate)));
        }
    }
  }
  if (c.has("constant_cycle_time_s"))
    spec.constant_cycle_time_s = c.getDouble("constant_cycle_time_s", 0.0, Range{0, 10, true, false});
  if (spec.timing == "profile" && spec.timing_profile.empty() && spec.constant_cycle_time_s <= 0)
    c.fail("timing", "timing = \"profile\" needs timing_profile = \"FILE\" or constant_cycle_time_s");
  if (spec.timing == "ideal" && (spec.cpu_scale > 0 || !spec.deadline_policy.empty()))
    c.fail(spec.cpu_scale > 0 ? "cpu_scale" : "deadline_policy",
           "no computation time is simulated with timing = \"ideal\" (no deadline can be missed)");
  if (spec.timing != "profile" && (!spec.timing_profile.empty() || spec.constant_cycle_time_s > 0))
    c.fail(spec.timing_profile.empty() ? "constant_cycle_time_s" : "timing_profile",
           fmt::format("only with timing = \"profile\" (timing is \"{}\")", spec.timing));

}

std::vector<std::string> scenarioNames(const io::ConfigTable& scenarios) {
  // In the order of the file (the TOML table itself is sorted by name): the table's rows follow it.
  std::vector<std::string> names = scenarios.keys();
  std::stable_sort(names.begin(), names.end(),
                   [&](const std::string& x, const std::string& y) { return scenarios.lineOf(x) < scenarios.lineOf(y); });
  for (const std::string& name : names)
    // The name goes into the jobs' file names: "../x" would write outside the campaign folder, "" a
    // hidden file.
    if (!isSafeName(name))
      scenarios.fail(name, fmt::format("scenario name '{}': expected letters, digits, '_' and '-' only (it names "
                                       "the scenario's files)", name));
  return names;
}

}  // namespace telewalk::runtime::campaign
