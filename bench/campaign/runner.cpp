#include "bench/campaign/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/io/files.hpp"
#include "bench/version.hpp"
#include "calibration/study/study.hpp"
#include "data/embedded.hpp"

namespace calbench::campaign {
namespace fs = std::filesystem;

namespace {

constexpr const char* database_name = "campaign.sqlite";
constexpr const char* campaign_name = "campaign.toml";
constexpr const char* lab_config_name = "lab_config.toml";

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The campaign as the folder holds it: the stored text, with its lab config from the folder.
Campaign campaign_in_folder(const fs::path& dir, const std::string& text) {
  Campaign c = parse_campaign(text, (dir / campaign_name).string(), dir);
  if (!c.config_file.empty()) c.config_file = fs::absolute(dir / lab_config_name).string();
  return c;
}

std::vector<RunRow> design_rows(const Campaign& c) {
  std::vector<RunRow> rows;
  for (const auto& run : calibration::design_runs(make_design(c), c.replicates, c.seed)) {
    RunRow row;
    row.kind = "design";
    row.point = run.point;
    row.std_order = run.point;
    row.run_order = run.run_order;
    row.point_type = std::string(calibration::point_type_name(run.point_type));
    row.replicate = run.replicate;
    row.coded = run.coded;
    row.actual = run.actual;
    row.seed = run.seed;
    rows.push_back(std::move(row));
  }
  return rows;
}

class ProgressLine {
 public:
  ProgressLine(std::string name, bool enabled) : name_(std::move(name)), enabled_(enabled), tty_(isatty(2)) {}
  /// On a terminal the line is redrawn in place; elsewhere (a log) one line per finished run.
  void draw(const StatusCounts& c, double elapsed, double eta, bool finished) {
    if (!enabled_ || (!tty_ && !finished)) return;
    char buf[256];
    std::snprintf(buf, sizeof buf, "campaign %s: %d/%d done, %d failed, %d running, %d pending; %.0f s", name_.c_str(),
                  c.done, c.total(), c.failed, c.running, c.pending, elapsed);
    std::string line = buf;
    if (eta >= 0) {
      std::snprintf(buf, sizeof buf, ", about %.0f s left", eta);
      line += buf;
    }
    std::fprintf(stderr, tty_ ? "\r%s   " : "%s\n", line.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  ~ProgressLine() {
    if (enabled_ && tty_ && drawn_) std::fprintf(stderr, "\n");
  }

 private:
  std::string name_;
  bool enabled_, tty_, drawn_ = false;
};

}  // namespace

fs::path run_folder(int run_id) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d", run_id);
  return fs::path("runs") / ("run_" + std::string(b));
}

LabTestSettings lab_settings(const Campaign& c) {
  LabTestSettings s;
  s.test = c.test;
  s.config_file = c.config_file;
  s.sets = c.sets;
  s.quick = c.quick;
  s.threads = c.threads;
  for (const auto& f : c.factors) s.keys.push_back(f.key);
  s.responses = {{c.response_name, c.response}};
  return s;
}

std::string rejected_input_message(const Campaign& c, int run_id, const calibration::Evaluation& evaluation) {
  return "run " + std::to_string(run_id) + " (calbench run " + c.test + ") rejected its input, so every run would: " +
         evaluation.detail;
}

bool is_campaign_folder(const fs::path& path) { return fs::is_directory(path) && fs::exists(path / database_name); }

CampaignFolder create_campaign_folder(const std::string& campaign_file, fs::path out) {
  std::string text, source;
  fs::path base;
  if (fs::is_regular_file(campaign_file)) {
    text = io::read_file(campaign_file);
    source = campaign_file;
    base = fs::path(campaign_file).parent_path();
  } else {
    const std::string key = campaign_file.rfind("embedded:", 0) == 0 ? campaign_file.substr(9) : campaign_file;
    const auto embedded = data::embedded_file(key);
    if (!embedded)
      throw std::invalid_argument(campaign_file + ": no such campaign file or folder (embedded campaigns: " + [] {
        std::string list;
        for (const auto& p : data::embedded_paths("campaigns/")) list += (list.empty() ? "" : ", ") + p;
        return list;
      }() + ")");
    text = std::string(*embedded);
    source = "embedded:" + key;
    base = fs::current_path();
  }
  const Campaign c = parse_campaign(text, source, base);
  if (out.empty()) out = c.name + "-campaign";
  if (is_campaign_folder(out)) {
    auto folder = open_campaign_folder(out);
    if (folder.db.campaign_toml() != text)
      throw std::invalid_argument(out.string() + " holds a different campaign than " + source +
                                  "; resume it with `calbench campaign run " + out.string() +
                                  "` or choose another --out");
    return folder;
  }
  if (!c.config_file.empty() && !fs::is_regular_file(c.config_file))
    throw std::invalid_argument(source + ": key 'campaign.config': no such file " + c.config_file);
  fs::create_directories(out);
  if (!c.config_file.empty()) fs::copy_file(c.config_file, out / lab_config_name, fs::copy_options::overwrite_existing);
  io::write_file_atomically(out / campaign_name, text);
  // The database is built under a temporary name and renamed, so a folder never holds a database
  // without its runs.
  const fs::path partial = out / "campaign.sqlite.partial";
  fs::remove(partial);
  fs::remove(out / "campaign.sqlite.partial-wal");
  fs::remove(out / "campaign.sqlite.partial-shm");
  {
    Database db = Database::create(partial, c, text);
    db.insert_runs(design_rows(c));
  }
  fs::rename(partial, out / database_name);
  return open_campaign_folder(out);
}

CampaignFolder open_campaign_folder(const fs::path& dir) {
  if (!is_campaign_folder(dir))
    throw std::invalid_argument(dir.string() + ": not a campaign folder (no " + database_name + " in it)");
  Database db = Database::open(dir / database_name);
  Campaign c = campaign_in_folder(dir, db.campaign_toml());
  return CampaignFolder{dir, std::move(c), std::move(db)};
}

CampaignLock::CampaignLock(const fs::path& dir) : lock_(dir / "campaign.lock") {
  if (!lock_.opened()) throw std::invalid_argument((dir / "campaign.lock").string() + ": cannot open the lock file");
  if (!lock_.held())
    throw std::invalid_argument(dir.string() + ": another `calbench campaign` process is running this campaign");
}

RunnerReport run_pending(CampaignFolder& folder, const RunnerOptions& options) {
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = options.jobs > 0 ? options.jobs : std::max(1, cores / folder.campaign.threads);
  LabTestEvaluator evaluator(lab_settings(folder.campaign));
  return evaluate_pending(folder, options, evaluator, jobs);
}

RunnerReport evaluate_pending(CampaignFolder& folder, const RunnerOptions& options, calibration::Evaluator& evaluator,
                              int jobs, ProgressStyle style) {
  const Campaign& c = folder.campaign;
  Database& db = folder.db;
  RunnerReport report;
  report.jobs = jobs;
  report.reset_running = db.reset_running();
  if (options.retry_failed) db.reset_failed();

  std::vector<RunRow> queue;
  for (auto& r : db.runs())
    if (r.status == "pending") queue.push_back(std::move(r));
  // Design runs first, then verification, each in run order (runs() sorts by kind first).
  const fs::path dir = fs::absolute(folder.dir);
  std::vector<calibration::Point> points;
  for (const auto& row : queue) points.push_back({row.actual, row.seed, dir / run_folder(row.run_id)});

  const double start = now_seconds();
  double finished_wall = 0;
  int finished_here = 0;
  std::string input_error;
  ProgressLine progress(c.name, options.show_progress && style == ProgressStyle::counts);
  auto draw = [&](bool finished) {
    const auto counts = db.counts();
    double eta = -1;
    if (finished_here > 0)
      eta = finished_wall / finished_here * (counts.pending + counts.running) / report.jobs;
    progress.draw(counts, now_seconds() - start, eta, finished);
  };
  calibration::BatchHooks hooks;
  hooks.started = [&](std::size_t i) {
    db.mark_running(queue[i].run_id, utc_timestamp(), run_folder(queue[i].run_id).string(), calbench::version);
    ++report.launched;
    draw(false);
  };
  hooks.finished = [&](std::size_t i, const calibration::Evaluation& e) {
    const RunRow& row = queue[i];
    // Status 2 is also how a lab test reports a measurement it cannot make (the repose test's
    // image pipeline on a pile too small to fit), which is one run's failure. Only while nothing
    // has succeeded yet does it mean the campaign's config is wrong for every run.
    if (e.status == calibration::EvaluationStatus::rejected && input_error.empty() && db.counts().done == 0)
      input_error = rejected_input_message(c, row.run_id, e);
    const std::optional<double> response = e.mean(c.response_name);
    const bool ok = response.has_value();
    // A run that finished but whose result lacks the campaign's response is a failure with a reason.
    const std::string error = ok || !e.error.empty()
                                  ? e.error
                                  : "the result has no response '" + c.response + "' (key campaign.response)";
    db.mark_finished(row.run_id, ok ? "done" : "failed", response, e.record, utc_timestamp(), e.wall_seconds, error);
    (ok ? report.done : report.failed) += 1;
    finished_wall += e.wall_seconds;
    ++finished_here;
    if (style == ProgressStyle::counts) {
      draw(true);
    } else if (options.show_progress) {
      const auto counts = db.counts();
      std::fprintf(stderr, "campaign %s: %d/%d done, %d failed, %d running, %d pending; %.0f s (run %d %s on %s in %.1f s)\n",
                   c.name.c_str(), counts.done, counts.total(), counts.failed, counts.running, counts.pending,
                   now_seconds() - start, row.run_id, ok ? "done" : "failed",
                   e.worker.empty() ? "this process" : e.worker.c_str(), e.wall_seconds);
      std::fflush(stderr);
    }
    return input_error.empty();
  };
  evaluator.evaluate_batch(points, jobs, hooks);
  report.wall_seconds = now_seconds() - start;
  report.counts = db.counts();
  if (!input_error.empty()) throw std::invalid_argument(input_error);
  return report;
}

}  // namespace calbench::campaign
