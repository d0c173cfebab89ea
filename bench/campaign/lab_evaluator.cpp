#include "bench/campaign/lab_evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bench/io/files.hpp"
#include "common/child_process.hpp"
#include "common/number_text.hpp"

namespace calbench::campaign {
namespace fs = std::filesystem;
namespace cal = calbench::calibration;
using json = nlohmann::json;

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string tail_of_file(const fs::path& file, std::size_t max_chars) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The node at a dotted key, or nullptr.
const json* node_at(const json& root, const std::string& dotted_key) {
  const json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted_key.find('.', start);
    const std::string part = dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
}

// The quantity at `key`: the number, and the summary beside it when the key is a summary's "mean".
cal::Quantity quantity_at(const json& root, const LabResponse& r, double value) {
  cal::Quantity q;
  q.name = r.name;
  q.mean = value;
  q.n = 1;
  q.samples = {value};
  const auto dot = r.key.rfind('.');
  const std::string last = dot == std::string::npos ? r.key : r.key.substr(dot + 1);
  const json* parent = dot == std::string::npos ? &root : node_at(root, r.key.substr(0, dot));
  if (last == "mean" && parent && parent->is_object() && parent->contains("n") && (*parent)["n"].is_number_integer()) {
    q.n = (*parent)["n"].get<int>();
    q.samples.clear();
    if (parent->contains("samples") && (*parent)["samples"].is_array())
      for (const auto& s : (*parent)["samples"])
        if (s.is_number()) q.samples.push_back(s.get<double>());
    if (parent->contains("sd") && (*parent)["sd"].is_number()) q.sd = (*parent)["sd"].get<double>();
  }
  return q;
}

}  // namespace

std::optional<double> response_value(const std::string& result_json, const std::string& dotted_key) {
  const json j = json::parse(result_json, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  const json* node = node_at(j, dotted_key);
  if (!node || !node->is_number()) return std::nullopt;
  return node->get<double>();
}

json settings_json(const LabTestSettings& s) {
  json responses = json::array();
  for (const auto& r : s.responses) responses.push_back({{"name", r.name}, {"key", r.key}});
  return {{"program", s.program.string()}, {"test", s.test},     {"config_file", s.config_file},
          {"sets", s.sets},                {"quick", s.quick},   {"threads", s.threads},
          {"keys", s.keys},                {"responses", responses}};
}

LabTestSettings settings_from_json(const json& j) {
  LabTestSettings s;
  s.program = j.at("program").get<std::string>();
  s.test = j.at("test").get<std::string>();
  s.config_file = j.at("config_file").get<std::string>();
  s.sets = j.at("sets").get<std::vector<std::string>>();
  s.quick = j.at("quick").get<bool>();
  s.threads = j.at("threads").get<int>();
  s.keys = j.at("keys").get<std::vector<std::string>>();
  for (const auto& r : j.at("responses")) s.responses.push_back({r.at("name").get<std::string>(), r.at("key").get<std::string>()});
  return s;
}

LabTestEvaluator::LabTestEvaluator(LabTestSettings settings) : settings_(std::move(settings)) {
  program_ = settings_.program.empty() ? fs::read_symlink("/proc/self/exe") : settings_.program;
}

std::vector<std::string> LabTestEvaluator::quantities() const {
  std::vector<std::string> out;
  for (const auto& r : settings_.responses) out.push_back(r.name);
  return out;
}

std::vector<std::string> LabTestEvaluator::arguments(const cal::Point& point) const {
  const auto& s = settings_;
  std::vector<std::string> args{"run",    s.test, "--json", "--out", point.artefacts.string(), "--seed",
                                std::to_string(point.seed), "--threads", std::to_string(s.threads)};
  if (s.quick) args.push_back("--quick");
  if (!s.config_file.empty()) {
    args.push_back("--config");
    args.push_back(s.config_file);
  }
  for (const auto& set : s.sets) {
    args.push_back("--set");
    args.push_back(set);
  }
  // The shortest text that reads back as the same double (0.45, not 0.45000000000000001).
  for (std::size_t f = 0; f < s.keys.size(); ++f) {
    args.push_back("--set");
    args.push_back(s.keys[f] + "=" + common::shortest_text(point.values[f]));
  }
  return args;
}

pid_t LabTestEvaluator::start(const cal::Point& point) const {
  cal::check_point(*this, point);
  if (point.artefacts.empty()) throw std::invalid_argument("a lab-test evaluation needs an artefact folder");
  const fs::path& out = point.artefacts;
  fs::remove_all(out);  // a half-written folder of an interrupted attempt
  fs::create_directories(out);
  common::SpawnOptions o;
  o.stdin_file = "/dev/null";
  o.stdout_file = out / "stdout.json";
  o.stderr_file = out / "stderr.log";
  o.die_with_parent = true;
  const auto child = common::spawn(program_, arguments(point), o);
  if (!child.started()) throw std::runtime_error(out.string() + ": " + child.error);
  return child.pid;
}

cal::Evaluation LabTestEvaluator::finish(int status, const cal::Point& point, double wall_seconds) const {
  cal::Evaluation e;
  e.artefacts = point.artefacts;
  e.wall_seconds = wall_seconds;
  const fs::path result_file = point.artefacts / "result.json";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(result_file)) {
    e.record = io::read_file(result_file);
    const json j = json::parse(e.record, nullptr, false);
    e.status = cal::EvaluationStatus::done;
    for (const auto& r : settings_.responses) {
      const json* node = j.is_discarded() ? nullptr : node_at(j, r.key);
      if (!node || !node->is_number()) {
        e.status = cal::EvaluationStatus::failed;
        e.error = "result.json has no number at '" + r.key + "'";
        e.quantities.clear();
        break;
      }
      e.quantities.push_back(quantity_at(j, r, node->get<double>()));
    }
    return e;
  }
  e.detail = tail_of_file(point.artefacts / "stderr.log", 2000);
  e.error = common::exit_text(status);
  if (!e.detail.empty()) e.error += ": " + e.detail;
  e.status = WIFEXITED(status) && WEXITSTATUS(status) == 2 ? cal::EvaluationStatus::rejected
                                                           : cal::EvaluationStatus::failed;
  return e;
}

cal::Evaluation LabTestEvaluator::evaluate(const cal::Point& point) {
  const double t0 = now_seconds();
  const pid_t pid = start(point);
  const auto status = common::wait_for(pid);
  if (!status) throw std::runtime_error("waitpid failed for " + point.artefacts.string());
  return finish(*status, point, now_seconds() - t0);
}

void LabTestEvaluator::evaluate_batch(const std::vector<cal::Point>& points, int jobs, const cal::BatchHooks& hooks) {
  jobs = std::max(1, jobs);
  std::map<pid_t, std::pair<std::size_t, double>> active;  // pid -> point, start
  std::size_t next = 0;
  bool more = true;
  while (true) {
    while (more && next < points.size() && static_cast<int>(active.size()) < jobs) {
      const std::size_t i = next++;
      if (hooks.started) hooks.started(i);
      const double t0 = now_seconds();
      active.emplace(start(points[i]), std::make_pair(i, t0));
    }
    if (active.empty()) return;
    const auto waited = common::wait_any();
    if (!waited) throw std::runtime_error("waitpid failed while running lab tests");
    const auto it = active.find(waited->first);
    if (it == active.end()) continue;  // not one of ours
    const auto [i, t0] = it->second;
    active.erase(it);
    const cal::Evaluation e = finish(waited->second, points[i], now_seconds() - t0);
    if (hooks.finished && !hooks.finished(i, e)) more = false;
  }
}

}  // namespace calbench::campaign
