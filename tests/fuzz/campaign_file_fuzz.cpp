// libFuzzer target: the campaign file's own tables (runtime/campaign.hpp: readCampaignTable,
// scenarioNames) on arbitrary TOML. Whatever the text: a ConfigError, or lists without repeats and
// scenario names that are safe in file names ([A-Za-z0-9_-]+).
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/config.hpp"
#include "runtime/campaign.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cp = telewalk::runtime::campaign;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const telewalk::io::ConfigFile f = telewalk::io::ConfigFile::parse(text, "fuzz.toml");
    const telewalk::io::ConfigTable root = f.root();
    cp::CampaignSpec spec;
    if (root.has("campaign")) {
      cp::readCampaignTable(root.table("campaign"), spec);
      if (!cp::firstRepeated(spec.solvers).empty() || spec.solvers.empty() || spec.seeds.empty()) std::abort();
      for (std::size_t i = 0; i < spec.seeds.size(); ++i)
        if (std::count(spec.seeds.begin(), spec.seeds.end(), spec.seeds[i]) != 1) std::abort();
    }
    if (root.has("scenarios"))
      for (const std::string& name : cp::scenarioNames(root.table("scenarios")))
        if (!cp::isSafeName(name)) std::abort();
  } catch (const telewalk::io::ConfigError&) {
  }
  return 0;
}
