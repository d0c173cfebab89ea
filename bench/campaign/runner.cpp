#include "bench/campaign/runner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/io/files.hpp"
#include "bench/version.hpp"
#include "data/embedded.hpp"
#include "common/number_text.hpp"

namespace calbench::campaign {
namespace fs = std::filesystem;

namespace {

constexpr const char* database_name = "campaign.sqlite";
constexpr const char* campaign_name = "campaign.toml";
constexpr const char* lab_config_name = "lab_config.toml";

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The shortest text that reads back as the same double (0.45, not 0.45000000000000001).
std::string number_text(double v) { return common::shortest_text(v); }

// The campaign as the folder holds it: the stored text, with its lab config from the folder.
Campaign campaign_in_folder(const fs::path& dir, const std::string& text) {
  Campaign c = parse_campaign(text, (dir / campaign_name).string(), dir);
  if (!c.config_file.empty()) c.config_file = fs::absolute(dir / lab_config_name).string();
  return c;
}

std::vector<RunRow> design_rows(const Campaign& c) {
  const auto design = make_design(c);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(design.runs()));
  for (Eigen::Index i = 0; i < design.runs(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return design.run_order[static_cast<std::size_t>(a)] < design.run_order[static_cast<std::size_t>(b)];
  });
  const Eigen::MatrixXd actual = design.actual();
  std::vector<RunRow> rows;
  // Replicate-major, so a campaign stopped half-way has whole passes over the design.
  for (int r = 1; r <= c.replicates; ++r)
    for (Eigen::Index i : order) {
      RunRow row;
      row.kind = "design";
      row.point = design.std_order[static_cast<std::size_t>(i)];
      row.std_order = row.point;
      row.run_order = static_cast<int>(rows.size()) + 1;
      row.point_type = std::string(calibration::point_type_name(design.point_types[static_cast<std::size_t>(i)]));
      row.replicate = r;
      for (Eigen::Index f = 0; f < design.coded.cols(); ++f) {
        row.coded.push_back(design.coded(i, f));
        row.actual.push_back(actual(i, f));
      }
      row.seed = c.seed + rows.size();
      rows.push_back(std::move(row));
    }
  return rows;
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

struct Child {
  RunRow row;
  LaunchedRun run;
};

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

std::optional<double> response_value(const std::string& result_json, const std::string& dotted_key) {
  nlohmann::json j = nlohmann::json::parse(result_json, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  const nlohmann::json* node = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted_key.find('.', start);
    const std::string part = dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return std::nullopt;
    node = &(*node)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!node->is_number()) return std::nullopt;
  return node->get<double>();
}

fs::path run_folder(int run_id) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d", run_id);
  return fs::path("runs") / ("run_" + std::string(b));
}

std::vector<std::string> run_arguments(const Campaign& c, const RunRow& row, const fs::path& out) {
  std::vector<std::string> args{"run", c.test, "--json", "--out", out.string(),
                                "--seed", std::to_string(row.seed), "--threads", std::to_string(c.threads)};
  if (c.quick) args.push_back("--quick");
  if (!c.config_file.empty()) {
    args.push_back("--config");
    args.push_back(c.config_file);
  }
  for (const auto& s : c.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  for (std::size_t f = 0; f < c.factors.size(); ++f) {
    args.push_back("--set");
    args.push_back(c.factors[f].key + "=" + number_text(row.actual[f]));
  }
  return args;
}

// Everything the child needs is prepared before fork: after it only async-signal-safe calls.
LaunchedRun launch_run(const fs::path& exe, const std::vector<std::string>& arguments, const fs::path& out) {
  LaunchedRun run;
  run.out = out;
  fs::remove_all(out);  // a half-written folder of an interrupted attempt
  fs::create_directories(out);
  std::vector<std::string> args{exe.string()};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_file = (out / "stdout.json").string(), err_file = (out / "stderr.log").string();
  const pid_t parent = getpid();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + out.string());
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the runner died before the line above
    const int o = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = open("/dev/null", O_RDONLY);
    if (o < 0 || e < 0 || in < 0) _exit(127);
    dup2(in, 0);
    dup2(o, 1);
    dup2(e, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  run.pid = pid;
  run.start = now_seconds();
  return run;
}

RunOutcome run_outcome(int status, const fs::path& out, const std::string& response_key, double wall_seconds) {
  RunOutcome r;
  r.wall_seconds = wall_seconds;
  const fs::path result_file = out / "result.json";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(result_file)) {
    r.result_json = io::read_file(result_file);
    r.response = response_value(r.result_json, response_key);
    if (!r.response) r.error = "result.json has no number at '" + response_key + "'";
  } else {
    r.stderr_tail = tail_of_file(out / "stderr.log", 2000);
    if (WIFSIGNALED(status))
      r.error = "killed by signal " + std::to_string(WTERMSIG(status));
    else
      r.error = "exit status " + std::to_string(WEXITSTATUS(status));
    if (!r.stderr_tail.empty()) r.error += ": " + r.stderr_tail;
    r.rejected_input = WIFEXITED(status) && WEXITSTATUS(status) == 2;
  }
  return r;
}

std::string rejected_input_message(const Campaign& c, int run_id, const RunOutcome& outcome) {
  return "run " + std::to_string(run_id) + " (calbench run " + c.test + ") rejected its input, so every run would: " +
         outcome.stderr_tail;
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

CampaignLock::CampaignLock(const fs::path& dir) {
  fd_ = open((dir / "campaign.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::invalid_argument((dir / "campaign.lock").string() + ": cannot open the lock file");
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    close(fd_);
    fd_ = -1;
    throw std::invalid_argument(dir.string() + ": another `calbench campaign` process is running this campaign");
  }
}

CampaignLock::~CampaignLock() {
  if (fd_ >= 0) close(fd_);
}

RunnerReport run_pending(CampaignFolder& folder, const RunnerOptions& options) {
  const Campaign& c = folder.campaign;
  Database& db = folder.db;
  RunnerReport report;
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  report.jobs = options.jobs > 0 ? options.jobs : std::max(1, cores / c.threads);
  report.reset_running = db.reset_running();
  if (options.retry_failed) db.reset_failed();
  const fs::path exe = fs::read_symlink("/proc/self/exe");

  std::vector<RunRow> queue;
  for (auto& r : db.runs())
    if (r.status == "pending") queue.push_back(std::move(r));
  // Design runs first, then verification, each in run order (runs() sorts by kind first).
  std::map<pid_t, Child> active;
  const double start = now_seconds();
  double finished_wall = 0;
  int finished_here = 0;
  std::string input_error;
  ProgressLine progress(c.name, options.show_progress);
  auto draw = [&](bool finished) {
    const auto counts = db.counts();
    double eta = -1;
    if (finished_here > 0)
      eta = finished_wall / finished_here * (counts.pending + counts.running) / report.jobs;
    progress.draw(counts, now_seconds() - start, eta, finished);
  };
  std::size_t next = 0;
  while (true) {
    while (input_error.empty() && next < queue.size() && static_cast<int>(active.size()) < report.jobs) {
      RunRow& row = queue[next++];
      const fs::path artefacts = run_folder(row.run_id);
      db.mark_running(row.run_id, utc_timestamp(), artefacts.string(), calbench::version);
      const fs::path out = fs::absolute(folder.dir) / artefacts;
      Child child{row, launch_run(exe, run_arguments(c, row, out), out)};
      ++report.launched;
      active.emplace(child.run.pid, std::move(child));
    }
    if (active.empty()) break;
    draw(false);
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("waitpid failed while running the campaign");
    }
    const auto it = active.find(pid);
    if (it == active.end()) continue;  // not one of ours
    Child child = std::move(it->second);
    active.erase(it);
    const RunOutcome outcome = run_outcome(status, child.run.out, c.response, now_seconds() - child.run.start);
    // Status 2 is also how a lab test reports a measurement it cannot make (the repose test's
    // image pipeline on a pile too small to fit), which is one run's failure. Only while nothing
    // has succeeded yet does it mean the campaign's config is wrong for every run.
    if (outcome.rejected_input && input_error.empty() && db.counts().done == 0)
      input_error = rejected_input_message(c, child.row.run_id, outcome);
    const double wall = outcome.wall_seconds;
    const std::optional<double>& response = outcome.response;
    const bool ok = response.has_value();
    db.mark_finished(child.row.run_id, ok ? "done" : "failed", response, outcome.result_json, utc_timestamp(), wall,
                     outcome.error);
    (ok ? report.done : report.failed) += 1;
    finished_wall += wall;
    ++finished_here;
    draw(true);
  }
  report.wall_seconds = now_seconds() - start;
  report.counts = db.counts();
  if (!input_error.empty()) throw std::invalid_argument(input_error);
  return report;
}

}  // namespace calbench::campaign
