#pragma once
// The small campaign the campaign, calibrate and reproduce tests run: a 2^2 factorial and its centre
// runs over the cheapest lab test, the immersion half of `calbench run density` at its lowest
// fidelity (no pour, a coarse particle, two samples; a few seconds a run). Factor A is the particle
// density (300-350 kg/m^3), B the plate density (7000-8000 kg/m^3); the response `difference` is the
// measured density minus the input particle density, so it depends on A. With a target, the
// optimiser aims the response at 10 kg/m^3 and two verification runs follow.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "bench/io/files.hpp"

namespace calbench::test {

struct SmallCampaign {
  std::string name = "small";
  std::string response = "difference";  ///< a key of the density test's result.json
  bool response_name = true;            ///< writes response_name = "Y" (the default name, spelled out)
  bool lowest_fidelity = true;          ///< quick = true and the sets above; false: the test's defaults
  std::optional<std::uint64_t> seed;    ///< [campaign] seed; none: the default (1)
  int center_points = 1;
  bool linear = true;                   ///< [analysis] model = "linear"; false: no [analysis] (quadratic)
  bool target = false;                  ///< [target] value = 10.0 and [verification] runs = 2
  std::uint64_t verification_seed = 500;
};

/// The campaign file's text (TOML, bench/campaign/campaign.hpp).
inline std::string small_campaign_toml(const SmallCampaign& c = {}) {
  std::string t = "\n[campaign]\nname = \"" + c.name + "\"\ntest = \"density\"\nresponse = \"" + c.response + "\"\n";
  if (c.response_name) t += "response_name = \"Y\"\n";
  if (c.lowest_fidelity)
    t += "quick = true\n"
         "sets = [\"bulk.enabled=false\", \"particle.level=coarse\", \"samples=2\", \"immersion.cells_per_diameter=20\"]\n";
  if (c.seed) t += "seed = " + std::to_string(*c.seed) + "\n";
  t += "[design]\nkind = \"factorial\"\nlevels = 2\ncenter_points = " + std::to_string(c.center_points) + "\n";
  t += "[[factor]]\nsymbol = \"A\"\nkey = \"material.particle_density\"\nlow = 300\nhigh = 350\n"
       "[[factor]]\nsymbol = \"B\"\nkey = \"material.plate_density\"\nlow = 7000\nhigh = 8000\n";
  if (c.linear) t += "[analysis]\nmodel = \"linear\"\n";
  if (c.target)
    t += "[target]\nvalue = 10.0\n[verification]\nruns = 2\nseed = " + std::to_string(c.verification_seed) + "\n";
  return t;
}

/// Writes small_campaign_toml(c) to `file` and returns the file.
inline std::filesystem::path write_small_campaign(const std::filesystem::path& file, const SmallCampaign& c = {}) {
  io::write_file_atomically(file, small_campaign_toml(c));
  return file;
}

/// A run's result JSON as two runs of the same simulation share it: the campaign folder (the two
/// campaigns live in different folders) replaced by "DIR", and every wall time dropped.
inline void drop_wall_times(nlohmann::json& j) {
  if (!j.is_object() && !j.is_array()) return;
  if (j.is_object()) j.erase("wall_seconds");
  for (auto& v : j) drop_wall_times(v);
}

inline nlohmann::json comparable_result(const std::string& result_json, const std::filesystem::path& campaign_dir) {
  std::string s = result_json;
  const std::string dir = std::filesystem::absolute(campaign_dir).string();
  for (std::size_t at = s.find(dir); at != std::string::npos; at = s.find(dir, at)) s.replace(at, dir.size(), "DIR");
  auto j = nlohmann::json::parse(s);
  drop_wall_times(j);
  return j;
}

}  // namespace calbench::test
