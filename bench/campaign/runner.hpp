#pragma once
// The campaign folder and its runner. A folder holds
//   campaign.toml     the campaign file as given (also in the database)
//   lab_config.toml   a copy of the campaign's `config` file, if it names one
//   campaign.sqlite   the database (bench/campaign/database.hpp)
//   campaign.lock     held (flock) by the one process that runs the campaign
//   runs/run_NNNN/    one folder per run: what `calbench run` wrote, its stdout and stderr
//
// Runs reach the simulation only through a calibration::Evaluator (calibration/evaluate/
// evaluator.hpp): by default the lab-test evaluator (bench/campaign/lab_evaluator.hpp), one CHILD
// PROCESS per run, `calbench run TEST --json --out runs/run_NNNN --seed S --threads T [--quick]
// [--config lab_config.toml] --set ... --set FACTOR_KEY=VALUE ...`, so a crash of one run cannot
// touch the database or the other runs; the MPI master (bench/campaign/mpi/) is another evaluator,
// whose workers start the same children. The runner alone writes the database, one transaction
// per state change: pending -> running (attempts + 1, started) when the evaluator starts the run,
// running -> done | failed (response, result JSON, finished, wall time, error) when it has ended.
// Killed at any moment, the runner leaves rows that are pending, done, failed, or running; on the
// next start (holding the lock, so nobody else runs them) the running ones go back to pending and
// everything pending is run. A child outlives a killed runner by no more than an instant: it gets
// SIGKILL when its parent dies (PR_SET_PDEATHSIG).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench/campaign/campaign.hpp"
#include "bench/campaign/database.hpp"
#include "bench/campaign/lab_evaluator.hpp"
#include "calibration/evaluate/evaluator.hpp"
#include "common/child_process.hpp"

namespace calbench::campaign {

struct CampaignFolder {
  std::filesystem::path dir;
  Campaign campaign;
  Database db;
};

/// A new campaign folder from a campaign file (a path, or an embedded data path such as
/// "campaigns/cotton_stalk_repose.toml"): writes campaign.toml and the database with every design
/// run pending. `out` empty: "<name>-campaign". If `out` already holds a database made from the
/// same campaign text, that folder is opened instead (a resume); a different text is an error.
CampaignFolder create_campaign_folder(const std::string& campaign_file, std::filesystem::path out);
/// An existing campaign folder; throws std::invalid_argument naming it if it is not one.
CampaignFolder open_campaign_folder(const std::filesystem::path& dir);
/// True if `path` is a folder with a campaign database.
bool is_campaign_folder(const std::filesystem::path& path);

/// The exclusive lock on a folder's campaign.lock, released when destroyed (or when the process
/// dies, however it dies). Throws std::invalid_argument if another process holds it.
class CampaignLock {
 public:
  explicit CampaignLock(const std::filesystem::path& dir);

 private:
  common::FileLock lock_;
};

struct RunnerOptions {
  int jobs = 0;               ///< runs at once; 0: the machine's cores / threads per run (at least 1)
  bool show_progress = true;  ///< a progress line on stderr
  bool retry_failed = false;  ///< failed runs go back to pending first
};

struct RunnerReport {
  int jobs = 0;
  int reset_running = 0;  ///< rows a killed runner had left running
  int launched = 0;
  int done = 0, failed = 0;  ///< of those launched here
  double wall_seconds = 0;
  StatusCounts counts;  ///< the whole database afterwards
};

/// Runs every pending run of the folder (any kind) with the campaign's lab-test evaluator
/// (lab_settings), `jobs` at once, until none is left. While no run of the campaign is done, a
/// child that exits with status 2 (its input was rejected: a wrong
/// config key or value) stops the campaign: no new run starts, and once the others end
/// std::invalid_argument is thrown with the child's message, since every other run would fail
/// alike. Later, status 2 is one failed run (lab tests also use it for a measurement they cannot make).
RunnerReport run_pending(CampaignFolder& folder, const RunnerOptions& options);

/// How run_pending reports progress on stderr: `counts`, a line of the database's counts redrawn in
/// place on a terminal (one per finished run elsewhere); `per_run`, one line per finished run with
/// the counts and which worker ran it (the MPI master's).
enum class ProgressStyle { counts, per_run };

/// Every pending run of the folder evaluated by `evaluator`, `jobs` at once, as run_pending does
/// it (the same bookkeeping, resume and stop on a rejected input): each pending row is a point
/// (its actual factor values, its seed, artefacts at DIR/runs/run_NNNN) and the evaluation's
/// quantity called response_name is the response.
RunnerReport evaluate_pending(CampaignFolder& folder, const RunnerOptions& options, calibration::Evaluator& evaluator,
                              int jobs, ProgressStyle progress = ProgressStyle::counts);

/// The lab-test evaluator of a campaign: its test, config, sets, fidelity and threads, the factors'
/// config keys as parameters and one response, named response_name, at the dotted key `response`.
LabTestSettings lab_settings(const Campaign& campaign);

/// The folder of run `run_id` relative to the campaign folder: "runs/run_0007".
std::filesystem::path run_folder(int run_id);

/// The error run_pending throws when run `run_id` rejected its input before any run was done.
std::string rejected_input_message(const Campaign& campaign, int run_id, const calibration::Evaluation& evaluation);

}  // namespace calbench::campaign
