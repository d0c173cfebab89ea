// `calbench gap validate`: the blind check of the gap diagnosis on synthetic data with a withheld
// effect (the rules are in bench/gap/validation.hpp). Cases can run in child processes of
// this program (`--jobs`): each child runs one case (`--case ID`, hidden) into the same folder, and
// the parent reads the outcome it left. The runs every case shares (the baselines, the signatures'
// neutral twins, then each candidate's signature) are made first by children of their own
// (`--prepare PART`, hidden), several at once, and the first case then runs alone, so no shared run
// is raced for.
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bench/cli/command.hpp"
#include "bench/gap/diagnose.hpp"
#include "bench/gap/validation.hpp"
#include "common/child_process.hpp"

namespace calbench::cli {
namespace {

namespace fs = std::filesystem;

struct ValidateArgs {
  gap::ValidationPlan plan;
  std::vector<std::string> sets;  ///< TEST:KEY=VALUE
  std::string out, case_id, prepare;
  int threads = 1, jobs = 1;
  bool json = false, keep_runs = false, done_only = false;
};

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void progress(const std::string& line) { std::fprintf(stderr, "gap validate: %s\n", line.c_str()); }

// One `calbench gap validate` per folder at a time: two would run the same cases twice. The
// children of --jobs inherit the lock, so a parent killed while they run leaves the folder locked
// until they have ended.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) : lock_(dir / ".lock", true) {
    if (!lock_.opened()) throw InputError((dir / ".lock").string() + ": cannot be opened for the folder's lock");
    if (!lock_.held()) throw InputError(dir.string() + ": another `calbench gap validate` is running in this folder");
  }

 private:
  common::FileLock lock_;
};

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const auto& x : list) s += (s.empty() ? "" : ",") + x;
  return s;
}

// The arguments that make a child run case `id` (flag "--case") or make a shared run ("--prepare")
// with the parent's settings.
std::vector<std::string> child_arguments(const ValidateArgs& a, const std::string& flag, const std::string& id) {
  std::vector<std::string> v{"gap", "validate", "--out", a.out, flag, id, "--seed", std::to_string(a.plan.seed),
                             "--controls", std::to_string(a.plan.controls), "--threads", std::to_string(a.threads),
                             "--confirm", std::to_string(a.plan.confirm), "--strengths", joined(a.plan.strengths)};
  if (!a.plan.effects.empty()) v.insert(v.end(), {"--effects", joined(a.plan.effects)});
  if (!a.plan.tests.empty()) v.insert(v.end(), {"--tests", joined(a.plan.tests)});
  if (!a.plan.candidates.empty()) v.insert(v.end(), {"--candidates", joined(a.plan.candidates)});
  if (a.plan.quick) v.push_back("--quick");
  if (a.keep_runs) v.push_back("--keep-runs");
  for (const auto& set : a.sets) v.insert(v.end(), {"--set", set});
  return v;
}

pid_t launch(const fs::path& exe, const std::vector<std::string>& arguments) {
  // The child's stdout stays out of the parent's (--json prints there); its stderr is the progress.
  common::SpawnOptions o;
  o.stdout_file = "/dev/null";
  const auto child = common::spawn(exe, arguments, o);
  if (!child.started()) throw std::runtime_error("gap validate: " + child.error);
  return child.pid;
}

std::string error_of(const fs::path& out, const std::string& id, const std::string& otherwise) {
  const fs::path file = out / "cases" / id / "error.txt";
  if (!fs::exists(file)) return otherwise;
  auto text = read_file(file);
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

// Runs one case here; a failure is written beside it (error.txt) and returned.
std::optional<std::string> run_here(const gap::ValidationCase& c, const gap::PlannedSuite& suite,
                                    const gap::ValidationRunOptions& options) {
  const fs::path error_file = options.out / "cases" / c.id / "error.txt";
  std::error_code ignored;
  fs::remove(error_file, ignored);
  try {
    gap::run_validation_case(c, suite, options);
    return std::nullopt;
  } catch (const std::exception& e) {
    fs::create_directories(error_file.parent_path());
    write_file_atomically(error_file, std::string(e.what()) + "\n");
    return std::string(e.what());
  }
}

// Runs one child of this program per item, `jobs` at once, with the arguments `arguments(item)`;
// `done(item, status, seconds)` as each exits (status as waitpid gives it).
template <class Item>
void run_in_children(int jobs, const std::vector<Item>& items,
                     const std::function<std::vector<std::string>(const Item&)>& arguments,
                     const std::function<void(const Item&, int, double)>& done) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  std::map<pid_t, std::pair<std::size_t, double>> active;
  std::size_t next = 0;
  while (next < items.size() || !active.empty()) {
    while (next < items.size() && static_cast<int>(active.size()) < jobs) {
      active.emplace(launch(exe, arguments(items[next])), std::make_pair(next, now_seconds()));
      ++next;
    }
    const auto waited = common::wait_any();
    if (!waited) throw std::runtime_error("gap validate: waitpid failed");
    const auto [pid, status] = *waited;
    const auto it = active.find(pid);
    if (it == active.end()) continue;
    const auto [k, t0] = it->second;
    active.erase(it);
    done(items[k], status, now_seconds() - t0);
  }
}

// Makes the shared runs of one phase (gap::shared_run_phases) in child processes. A failure is
// only reported: the first case then makes that run itself and says why it fails.
void prepare_in_children(const ValidateArgs& a, const std::vector<std::string>& parts) {
  run_in_children<std::string>(
      a.jobs, parts, [&](const std::string& part) { return child_arguments(a, "--prepare", part); },
      [](const std::string& part, int status, double seconds) {
        char line[256];
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        std::snprintf(line, sizeof line, "shared runs %s: %s, %.0f s", part.c_str(),
                      ok ? "ready" : "failed (the first case makes them and reports why)", seconds);
        progress(line);
      });
}

void validate(ValidateArgs& a) {
  if (a.jobs < 1) throw InputError("gap validate: expected --jobs >= 1");
  a.plan.sets = gap::parse_test_sets(a.sets, "gap validate --set");
  const auto suite = gap::plan_validation(a.plan);
  const fs::path out = a.out;
  gap::ValidationRunOptions options;
  options.plan = a.plan;
  options.out = out;
  options.threads = a.threads;
  options.keep_runs = a.keep_runs;
  options.log = progress;

  if (!a.prepare.empty()) {  // a child of --jobs making shared runs
    gap::prepare_validation_run(a.prepare, suite, options);
    return;
  }
  if (!a.case_id.empty()) {  // a child of --jobs
    const auto it = std::find_if(suite.cases.begin(), suite.cases.end(),
                                 [&](const gap::ValidationCase& c) { return c.id == a.case_id; });
    if (it == suite.cases.end()) throw InputError("gap validate --case: no case '" + a.case_id + "' in this plan");
    if (const auto failure = run_here(*it, suite, options)) throw std::runtime_error(*failure);
    return;
  }

  fs::create_directories(out);
  // --done-only runs nothing, so it may look at a folder another validate is still filling.
  std::optional<FolderLock> lock;
  if (!a.done_only) lock.emplace(out);
  const auto plan = gap::plan_json(a.plan, suite);
  const fs::path plan_file = out / "plan.json";
  if (fs::exists(plan_file)) {
    const auto old = nlohmann::json::parse(read_file(plan_file));
    if (old.value("settings", nlohmann::json()) != plan["settings"])
      throw InputError(plan_file.string() + ": this folder holds a validation with other settings (" +
                       old.value("settings", nlohmann::json()).dump() + ", now " + plan["settings"].dump() +
                       "); use another --out, or remove the folder");
  }
  write_file_atomically(plan_file, plan.dump(2) + "\n");
  for (const auto& n : suite.notes) progress("note: " + n);

  std::vector<const gap::ValidationCase*> pending;
  for (const auto& c : suite.cases)
    if (!gap::finished_case(out, c)) pending.push_back(&c);
  progress(std::to_string(suite.cases.size()) + " cases (" + std::to_string(suite.cases.size() - pending.size()) +
           " done before), tests " + joined(suite.tests) + ", " + std::to_string(suite.candidates.size()) +
           " candidate effects" + (a.plan.quick ? ", --quick" : ""));

  gap::FailedCases failed;
  if (a.done_only) {
    // Score what is done; the rest is listed, not run (a suite stopped part way, or a look midway).
    for (const auto* c : pending)
      failed.emplace_back(c->id, "not run (--done-only: " + std::to_string(suite.cases.size() - pending.size()) + " of " +
                                     std::to_string(suite.cases.size()) + " cases scored)");
    pending.clear();
  }
  int finished = 0;
  const double start = now_seconds();
  auto report = [&](const gap::ValidationCase& c, double seconds) {
    ++finished;
    std::string line = "[" + std::to_string(finished) + "/" + std::to_string(pending.size()) + "] " + c.id;
    if (const auto o = gap::finished_case(out, c)) {
      const std::string answer = o->answer();
      line += ": answer " + answer +
              (c.control() ? (answer == "none" ? " (ok)" : " (false alarm)") : (answer == c.effect ? " (hit)" : " (miss)"));
    } else {
      line += ": FAILED: " + failed.back().second;
    }
    char tail[96];
    std::snprintf(tail, sizeof tail, ", %.0f s; %.0f s in all", seconds, now_seconds() - start);
    progress(line + tail);
  };

  std::size_t next = 0;
  // With --jobs, the runs every case shares are made first, several at once (each phase's parts are
  // independent); the first case then finds them cached. Without, the first case makes them.
  if (!pending.empty() && a.jobs > 1)
    for (const auto& phase : gap::shared_run_phases(suite)) prepare_in_children(a, phase);
  // The first pending case here and alone: it fills whatever shared runs are still missing (and the
  // confirming runs), which the cases after it would otherwise race for.
  if (!pending.empty()) {
    const double t0 = now_seconds();
    if (const auto failure = run_here(*pending[0], suite, options)) failed.emplace_back(pending[0]->id, *failure);
    report(*pending[0], now_seconds() - t0);
    next = 1;
  }
  if (a.jobs == 1) {
    for (; next < pending.size(); ++next) {
      const double t0 = now_seconds();
      if (const auto failure = run_here(*pending[next], suite, options)) failed.emplace_back(pending[next]->id, *failure);
      report(*pending[next], now_seconds() - t0);
    }
  } else {
    const std::vector<const gap::ValidationCase*> rest(pending.begin() + static_cast<std::ptrdiff_t>(next), pending.end());
    run_in_children<const gap::ValidationCase*>(
        a.jobs, rest, [&](const gap::ValidationCase* const& c) { return child_arguments(a, "--case", c->id); },
        [&](const gap::ValidationCase* const& c, int status, double seconds) {
          if (!gap::finished_case(out, *c)) {
            const std::string why = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status)) : "killed";
            failed.emplace_back(c->id, error_of(out, c->id, why));
          }
          report(*c, seconds);
        });
  }

  std::vector<gap::CaseOutcome> outcomes;
  for (const auto& c : suite.cases)
    if (auto o = gap::finished_case(out, c)) outcomes.push_back(std::move(*o));
  const auto scores = gap::score_validation(outcomes, suite.candidates);
  const auto j = gap::write_validation(out, outcomes, scores, failed);
  if (a.json)
    std::cout << j.dump(2) << '\n';
  else
    std::cout << gap::validation_summary(outcomes, scores, failed) << "\nwrote " << (out / "validation.json").string()
              << ", cases.csv, confusion.csv, confusion.png, summary.txt\n";
  if (!failed.empty() && !a.done_only)
    throw std::runtime_error("gap validate: " + std::to_string(failed.size()) + " case(s) failed (see " +
                             (out / "summary.txt").string() + "); run the command again to retry them");
}

void add(CLI::App& root) {
  auto& g = group(root, "gap", "Sim-to-real gap: effects the baseline leaves out, synthetic data, diagnosis");
  static ValidateArgs a;
  auto* v = g.add_subcommand("validate", "Check the diagnosis blind on synthetic data with a withheld effect");
  v->footer(
      "Cases: every effect touching the measured tests at two strengths (half and full way from neutral to the "
      "farther end of its range, in log for a factor; each non-neutral choice), plus --controls cases with no effect. "
      "Each case synthesises measurements with its own seed (gap synth) and diagnoses them blind against one shared "
      "baseline and signature cache in DIR/runs. Scores: top-1, top-2, a confusion matrix, false alarms on the "
      "controls, the gap removed. A case whose DIR/cases/ID/outcome.json exists is not run again. Writes "
      "validation.json, cases.csv, confusion.csv, confusion.png, summary.txt; --json prints {\"cases\", \"top1\", "
      "\"top2\", \"confusion\", \"false_alarms\", \"gap_removed\"}.");
  v->add_option("--out", a.out, "Folder of the suite (resumable)")->required();
  v->add_option("--effects", a.plan.effects, "Hidden effects (default: every effect touching the tests)")->delimiter(',');
  v->add_option("--strengths", a.plan.strengths, "Strengths of number parameters: half, full (default: both)")
      ->delimiter(',');
  v->add_option("--tests", a.plan.tests, "Measured lab tests (default: every test an effect touches)")->delimiter(',');
  v->add_option("--candidates", a.plan.candidates, "The diagnosis' candidate effects (default: the whole catalogue)")
      ->delimiter(',');
  v->add_option("--controls", a.plan.controls, "Cases with no effect, each its own seed")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  v->add_option("--seed", a.plan.seed, "Seed of the baseline and signatures; the cases' seeds derive from it")
      ->capture_default_str();
  v->add_flag("--quick", a.plan.quick, "Lowest fidelity of every lab test");
  v->add_option("--confirm", a.plan.confirm, "Confirming runs of the top K effects per diagnosis")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  v->add_option("--set", a.sets,
                "TEST:KEY=VALUE override of every run of a lab test, synthetic and diagnostic (repeatable; e.g. "
                "repose:repeats=3 gives a --quick pile a spread)");
  v->add_option("--threads", a.threads, "OpenMP threads per simulation")->capture_default_str()->check(CLI::Range(1, 256));
  v->add_option("--jobs", a.jobs, "Cases run at once, in child processes")->capture_default_str()->check(CLI::Range(1, 64));
  v->add_flag("--keep-runs", a.keep_runs, "Keep each case's synthetic runs in DIR/synth/ID (they name the effect)");
  v->add_flag("--done-only", a.done_only,
             "Run nothing: score the cases done so far (the others are listed as not run); exit status 0");
  v->add_flag("--json", a.json, "Print the suite's JSON");
  v->add_option("--case", a.case_id, "Run only this case (how --jobs starts its children)")->group("");
  v->add_option("--prepare", a.prepare, "Make one group of shared runs (how --jobs starts its children)")->group("");
  v->callback([] { validate(a); });
}

const CommandRegistration registration{63, add};

}  // namespace
}  // namespace calbench::cli
