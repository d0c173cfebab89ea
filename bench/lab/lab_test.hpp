#pragma once
// The virtual lab tests of section 2.3-2.4 of the paper (Liu et al., cotton stalk DEM calibration):
// each test is one file in bench/lab/ that registers itself here with its name, a one-line summary
// and its default config (a TOML file in data/lab/, the paper's procedure), e.g.
//
//   namespace { LabResult run(const config::Table& c, RunContext& ctx) { ... } }
//   const LabTestRegistration registration{"density", "Particle density by liquid immersion (2.3.1)",
//                                          "lab/density.toml", run};
//
// `calbench run NAME [--config FILE] [--set key=value ...] [--out DIR] [--json] [--quick]` reads the
// default, layers the user's file and --set values over it, calls the test, rejects any key the test
// never read, and writes result.json (plus whatever series and plots the test added) into DIR.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "dem/simulation.hpp"

namespace calbench::lab {

/// Progress of a long run on the terminal (stderr, only when it is a terminal): a bar, the
/// fraction done, elapsed time and an estimate of the time left, redrawn at most 5 times a second.
class Progress {
 public:
  Progress(std::string label, bool enabled);
  ~Progress();
  void update(double fraction, const std::string& detail = {});
  void finish();

 private:
  std::string label_;
  bool enabled_;
  double start_, last_draw_ = -1.0;
};

/// What a test gets besides its config.
struct RunContext {
  std::filesystem::path out;  ///< output folder (exists); write artefacts with write_artefact()
  std::uint64_t seed = 1;     ///< base seed; repeat k uses a seed derived from it
  bool quick = false;         ///< lowest fidelity (for tests and previews): fewer repeats, coarser particles
  int threads = 1;            ///< OpenMP threads for the simulations
  bool show_progress = true;
  /// What defined this run's config, as result.json records them: the default's and the user's
  /// file ("embedded:lab/NAME.toml", then --config's) and the --set overrides in order. A test that
  /// re-measures an earlier run's state (repose's measurement.piles_from) checks that run's against these.
  std::vector<std::string> config_sources, sets;
  std::vector<std::string> artefacts;  ///< files written so far, relative to out
  /// Call once the whole config has been read (before the long part): rejects unknown keys now
  /// rather than after minutes of simulation.
  std::function<void()> config_read = [] {};

  /// Writes a file into the output folder atomically and records it as an artefact.
  void write_artefact(const std::string& name, const std::string& contents);
  /// A PNG plot through gnuplot: `script` is gnuplot commands that plot from the data file(s) it
  /// names (written first, with write_artefact); the terminal and output are set here. A missing
  /// gnuplot is not an error for the result: the plot is skipped and a warning printed.
  void plot(const std::string& png_name, const std::string& script);
};

/// What a test measured: the quantity of the paper's equation, over repeats.
struct LabResult {
  std::string quantity;       ///< e.g. "coefficient of restitution"
  std::string symbol;         ///< e.g. "e"
  std::string unit;           ///< "" for dimensionless
  std::string equation;       ///< which of the paper's equations computed it, e.g. "eq. (7)"
  std::vector<double> samples;  ///< one value per repeat
  double input = 0.0;         ///< the contact-level input the test should give back, if any
  bool has_input = false;
  nlohmann::json inputs = nlohmann::json::object();   ///< the parameters that went in
  nlohmann::json details = nlohmann::json::object();  ///< anything else worth keeping (fits, diagnostics)
};

/// SplitMix64 (Steele, Lea, Flood 2014): a well-mixed 64-bit hash, so that repeat k of a run gets the
/// seed splitmix64(splitmix64(base) + k) and neighbouring base seeds give unrelated streams.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// contact.clump_mass: "body" (the default: each constituent's contacts carry the whole stalk's mass)
/// or "share" (its volume share); see dem::ClumpContactMass.
inline dem::ClumpContactMass read_clump_mass(const config::Table& contact) {
  return contact.choice("clump_mass", {"body", "share"}, "body") == "share" ? dem::ClumpContactMass::share
                                                                             : dem::ClumpContactMass::body;
}
inline const char* clump_mass_name(dem::ClumpContactMass m) {
  return m == dem::ClumpContactMass::share ? "share" : "body";
}

/// mean, sd (n-1), n and standard error of the samples, as JSON.
nlohmann::json summarise(const std::vector<double>& samples);

using LabRunner = std::function<LabResult(const config::Table& config, RunContext& context)>;

struct LabTestRegistration {
  LabTestRegistration(const char* name, const char* summary, const char* default_config, LabRunner run);
};

struct LabTest {
  std::string name, summary, default_config;  ///< default_config: path in data/
  LabRunner run;
};

/// The registered tests, in name order.
std::vector<LabTest> lab_tests();
/// Throws std::invalid_argument naming the known tests if there is none called `name`.
const LabTest& find_lab_test(const std::string& name);

struct LabRunOptions {
  std::string config_file;          ///< layered over the default; empty for none
  std::vector<std::string> sets;    ///< "key=value", layered last
  std::filesystem::path out;        ///< empty: "<name>-out"
  std::uint64_t seed = 1;
  bool quick = false;
  int threads = 1;
  bool show_progress = true;
};

/// Runs a test end to end: config, run, unknown-key check, result.json (written last, atomically,
/// so a failed run never leaves a result that looks finished). Returns the result JSON.
nlohmann::json run_lab_test(const std::string& name, const LabRunOptions& options);

/// The default config of a test after layering (for `calbench run NAME --print-config`).
std::string default_config_text(const std::string& name);

}  // namespace calbench::lab
