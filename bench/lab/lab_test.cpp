#include "bench/lab/lab_test.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <stdexcept>

#include "bench/io/files.hpp"
#include "bench/version.hpp"
#include "data/embedded.hpp"

namespace calbench::lab {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::map<std::string, LabTest>& registry() {
  static std::map<std::string, LabTest> tests;
  return tests;
}

std::string known_names() {
  std::string names;
  for (const auto& [name, test] : registry()) {
    if (!names.empty()) names.append(", ");
    names.append(name);
  }
  return names;
}

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out.append("'\\''");
    else
      out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

}  // namespace

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && isatty(STDERR_FILENO)), start_(now_seconds()) {}

Progress::~Progress() { finish(); }

void Progress::update(double fraction, const std::string& detail) {
  if (!enabled_) return;
  const double t = now_seconds();
  if (last_draw_ >= 0 && t - last_draw_ < 0.2 && fraction < 1.0) return;
  last_draw_ = t;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double elapsed = t - start_;
  const int width = 24, filled = static_cast<int>(width * fraction);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), ' ');
  if (fraction > 0.01)
    std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.0f s, about %.0f s left  %s   ", label_.c_str(), bar.c_str(),
                 100.0 * fraction, elapsed, elapsed * (1.0 - fraction) / fraction, detail.c_str());
  else
    std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.0f s  %s   ", label_.c_str(), bar.c_str(), 100.0 * fraction, elapsed,
                 detail.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || last_draw_ < 0) return;
  std::fprintf(stderr, "\n");
  last_draw_ = -1.0;
  enabled_ = false;
}

void RunContext::write_artefact(const std::string& name, const std::string& contents) {
  io::write_file_atomically(out / name, contents);
  if (std::find(artefacts.begin(), artefacts.end(), name) == artefacts.end()) artefacts.push_back(name);
}

void RunContext::plot(const std::string& png_name, const std::string& script) {
  const std::string tmp_png = png_name + ".partial.png";
  const std::string full = "set terminal pngcairo size 900,650 font 'Sans,11'\nset output " +
                           shell_quoted(tmp_png) + "\n" + script + "\nunset output\n";
  const std::string script_name = png_name.substr(0, png_name.rfind('.')) + ".gp";
  write_artefact(script_name, full);
  const std::string command = "cd " + shell_quoted(out.string()) + " && gnuplot " + shell_quoted(script_name) +
                              " > /dev/null 2>" + shell_quoted(script_name + ".log");
  if (std::system(command.c_str()) != 0 || !std::filesystem::exists(out / tmp_png)) {
    std::fprintf(stderr, "warning: gnuplot could not draw %s (see %s.log); the result is unaffected\n",
                 png_name.c_str(), script_name.c_str());
    return;
  }
  std::filesystem::rename(out / tmp_png, out / png_name);
  std::filesystem::remove(out / (script_name + ".log"));
  if (std::find(artefacts.begin(), artefacts.end(), png_name) == artefacts.end()) artefacts.push_back(png_name);
}

nlohmann::json summarise(const std::vector<double>& samples) {
  const auto n = samples.size();
  nlohmann::json j{{"n", n}};
  if (n == 0) return j;
  const double mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(n);
  double ss = 0.0;
  for (double x : samples) ss += (x - mean) * (x - mean);
  j["mean"] = mean;
  if (n > 1) {
    const double sd = std::sqrt(ss / static_cast<double>(n - 1));
    j["sd"] = sd;
    j["standard_error"] = sd / std::sqrt(static_cast<double>(n));
  } else {
    j["sd"] = nullptr;
    j["standard_error"] = nullptr;
  }
  j["min"] = *std::min_element(samples.begin(), samples.end());
  j["max"] = *std::max_element(samples.begin(), samples.end());
  return j;
}

LabTestRegistration::LabTestRegistration(const char* name, const char* summary, const char* default_config,
                                         LabRunner run) {
  registry()[name] = LabTest{name, summary, default_config, std::move(run)};
}

std::vector<LabTest> lab_tests() {
  std::vector<LabTest> out;
  for (const auto& [name, test] : registry()) out.push_back(test);
  return out;
}

const LabTest& find_lab_test(const std::string& name) {
  const auto it = registry().find(name);
  if (it == registry().end())
    throw std::invalid_argument("no lab test called '" + name + "'; the tests are: " + known_names());
  return it->second;
}

std::string default_config_text(const std::string& name) {
  return std::string(data::require_embedded_file(find_lab_test(name).default_config));
}

nlohmann::json run_lab_test(const std::string& name, const LabRunOptions& options) {
  const LabTest& test = find_lab_test(name);
  auto document = config::Document::parse(default_config_text(name), "embedded:" + test.default_config);
  if (!options.config_file.empty()) {
    auto user = config::Document::parse_file(options.config_file);
    user.take_section("quick", false);  // a user's own [quick] section would be silently unused
    document.overlay(user);
  }
  document.take_section("quick", options.quick);
  for (const auto& s : options.sets) document.set(s);

  RunContext context;
  context.out = options.out.empty() ? std::filesystem::path(name + "-out") : options.out;
  context.seed = options.seed;
  context.quick = options.quick;
  context.threads = options.threads;
  context.show_progress = options.show_progress;
  context.config_sources = {"embedded:" + test.default_config};
  if (!options.config_file.empty()) context.config_sources.push_back(options.config_file);
  context.sets = options.sets;
  std::filesystem::create_directories(context.out);
  // A result from an earlier run stays until this one has a result to put in its place.
  const config::Table root = document.root();
  context.config_read = [root] { root.finish_all(); };
  const double start = now_seconds();
  LabResult result = test.run(root, context);
  root.finish_all();
  const double wall = now_seconds() - start;

  nlohmann::json j{{"test", name},
                   {"quantity", result.quantity},
                   {"symbol", result.symbol},
                   {"unit", result.unit},
                   {"equation", result.equation}};
  j.update(summarise(result.samples));
  j["samples"] = result.samples;
  if (result.has_input) {
    j["input"] = result.input;
    if (j.contains("mean")) {
      j["difference"] = j["mean"].get<double>() - result.input;
      j["relative_difference"] = (j["mean"].get<double>() - result.input) / result.input;
    }
  }
  j["inputs"] = result.inputs;
  j["details"] = result.details;
  j["seed"] = options.seed;
  j["quick"] = options.quick;
  j["threads"] = options.threads;
  j["version"] = calbench::version;
  j["wall_seconds"] = wall;
  j["config_sources"] = context.config_sources;
  j["sets"] = options.sets;
  j["artefacts"] = context.artefacts;
  j["out"] = context.out.string();
  io::write_file_atomically(context.out / "result.json", j.dump(2) + "\n");
  return j;
}

}  // namespace calbench::lab
