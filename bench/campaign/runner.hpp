#pragma once
// The campaign folder and its runner. A folder holds
//   campaign.toml     the campaign file as given (also in the database)
//   lab_config.toml   a copy of the campaign's `config` file, if it names one
//   campaign.sqlite   the database (bench/campaign/database.hpp)
//   campaign.lock     held (flock) by the one process that runs the campaign
//   runs/run_NNNN/    one folder per run: what `calbench run` wrote, its stdout and stderr
//
// Each run is a CHILD PROCESS, `calbench run TEST --json --out runs/run_NNNN --seed S --threads T
// [--quick] [--config lab_config.toml] --set ... --set FACTOR_KEY=VALUE ...`, fork/exec of the
// running program (/proc/self/exe), so a crash of one run cannot touch the database or the other
// runs. The runner alone writes the database, one transaction per state change: pending -> running
// (attempts + 1, started) before the child starts, running -> done | failed (response, result
// JSON, finished, wall time, error) after it ended. Killed at any moment, the runner leaves rows
// that are pending, done, failed, or running; on the next start (holding the lock, so nobody else
// runs them) the running ones go back to pending and everything pending is run. A child outlives a
// killed runner by no more than an instant: it gets SIGKILL when its parent dies (PR_SET_PDEATHSIG).
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench/campaign/campaign.hpp"
#include "bench/campaign/database.hpp"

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
  ~CampaignLock();
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

 private:
  int fd_ = -1;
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

/// Runs every pending run of the folder (any kind), `jobs` at once, until none is left. While no
/// run of the campaign is done, a child that exits with status 2 (its input was rejected: a wrong
/// config key or value) stops the campaign: no new run starts, and once the others end
/// std::invalid_argument is thrown with the child's message, since every other run would fail
/// alike. Later, status 2 is one failed run (lab tests also use it for a measurement they cannot make).
RunnerReport run_pending(CampaignFolder& folder, const RunnerOptions& options);

/// One run's launch and reading, as run_pending does them, for runners elsewhere (the MPI workers
/// of bench/campaign/mpi/): the same child, the same folder, the same judgement of how it ended.
///
/// The folder of run `run_id` relative to the campaign folder: "runs/run_0007".
std::filesystem::path run_folder(int run_id);
/// The child's arguments after the program path: `run TEST --json --out OUT --seed S --threads T ...`.
std::vector<std::string> run_arguments(const Campaign& campaign, const RunRow& row, const std::filesystem::path& out);

struct LaunchedRun {
  pid_t pid = -1;
  std::filesystem::path out;
  double start = 0;  ///< [s] steady clock
};
/// Empties `out` and starts `exe args...` there, its stdout and stderr in out/stdout.json and
/// out/stderr.log, killed (SIGKILL) if the calling process dies. Does not wait.
LaunchedRun launch_run(const std::filesystem::path& exe, const std::vector<std::string>& args,
                       const std::filesystem::path& out);

struct RunOutcome {
  std::optional<double> response;  ///< set: the run is done; unset: it failed, see `error`
  std::string result_json;
  std::string error;
  bool rejected_input = false;  ///< it exited with status 2 (see run_pending)
  std::string stderr_tail;
  double wall_seconds = 0;
};
/// The outcome of a child that ended with waitpid status `wait_status`, read from its folder `out`.
RunOutcome run_outcome(int wait_status, const std::filesystem::path& out, const std::string& response_key,
                       double wall_seconds);
/// The error run_pending throws when run `run_id` rejected its input before any run was done.
std::string rejected_input_message(const Campaign& campaign, int run_id, const RunOutcome& outcome);

/// The value at a dotted key of a result JSON ("mean", "details.geometric.mean"), if it is a number.
std::optional<double> response_value(const std::string& result_json, const std::string& dotted_key);

}  // namespace calbench::campaign
