// `calbench calibrate CAMPAIGN|DIR`: a whole calibration campaign in one command, as in sections
// 2.5-3.2 of Liu et al. (cotton stalk DEM calibration, open access): the design runs, the response
// surface and optimum to the target, the verification runs at the optimum (the steps of `campaign
// run`, `campaign analyze` and `campaign verify`, bench/campaign/distributed.hpp). Under an MPI
// launcher, `mpirun -np N calbench calibrate ...`, rank 0 keeps the campaign folder and its database
// and ranks 1..N-1 run the simulations, one run at a time each (bench/campaign/mpi/mpi_runner.hpp).
// Otherwise (no launcher, one rank, or a build without MPI) the serial runner runs them on this
// machine. Killed at any moment, the same command on the folder finishes the campaign.
//
// --json keys (a public interface):
//   folder, campaign, test, mode ("serial" | "mpi"), ranks, workers (runs at once), threads_per_run,
//   design {jobs, reset_running, launched, done, failed, wall_seconds, counts {pending, running,
//   done, failed, total}} (this session's design runs), analysis {fit, optimum} (of the stored
//   `campaign analyze --json`; optimum only with a target), verification (null without a target,
//   else the keys of `campaign verify --json`: target, optimum {factors, coded, predicted}, runs
//   [{run_id, seed, status, response, relative_error}], done, failed, mean, sd,
//   relative_error_of_mean, mean_absolute_relative_error, plus session {jobs, reset_running,
//   launched, done, failed, wall_seconds}), runs_per_rank (mpi: runs finished by each rank, rank 0
//   included with 0; serial: null), counts {design, verification}, wall_seconds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>

#include <nlohmann/json.hpp>

#include "bench/campaign/distributed.hpp"
#include "bench/campaign/mpi/mpi_runner.hpp"
#include "bench/cli/campaign_json.hpp"
#include "bench/cli/command.hpp"
#include "common/number_text.hpp"

namespace calbench::cli {
namespace {

namespace cp = calbench::campaign;
using ojson = nlohmann::ordered_json;

struct Args {
  std::string target;
  std::string out;
  int jobs = 0;
  bool json = false;
  bool retry_failed = false;
  bool no_progress = false;
};

std::string fmt(double v, const char* format = "%.6g") { return common::printf_text(format, v); }

ojson session_json(const cp::RunnerReport& r) {
  return {{"jobs", r.jobs}, {"reset_running", r.reset_running}, {"launched", r.launched},
          {"done", r.done}, {"failed", r.failed},               {"wall_seconds", r.wall_seconds}};
}

struct Mode {
  std::string name = "serial";
  int ranks = 1;
  const std::vector<int>* runs_per_rank = nullptr;
};

// Runs at once: the design session's, or the verification session's when a resume had no design runs left.
int workers(const cp::CalibrationReport& r) { return std::max(r.design.jobs, r.verification ? r.verification->jobs : 0); }

void print(const Args& a, const cp::CampaignFolder& folder, const cp::CalibrationReport& r, const Mode& mode) {
  const auto& c = folder.campaign;
  const ojson analysis = ojson::parse(r.analysis_json);
  ojson j{{"folder", folder.dir.string()}, {"campaign", c.name}, {"test", c.test}, {"mode", mode.name},
          {"ranks", mode.ranks}, {"workers", workers(r)}, {"threads_per_run", c.threads}};
  j["design"] = session_json(r.design);
  j["design"]["counts"] = counts_json(folder.db.counts("design"));
  j["analysis"] = {{"fit", analysis["fit"]}};
  if (analysis.contains("optimum")) j["analysis"]["optimum"] = analysis["optimum"];
  if (r.verification) {
    j["verification"] = verification_json(folder, analysis);
    j["verification"]["session"] = session_json(*r.verification);
  } else {
    j["verification"] = nullptr;
  }
  j["runs_per_rank"] = mode.runs_per_rank ? ojson(*mode.runs_per_rank) : ojson(nullptr);
  j["counts"] = {{"design", counts_json(folder.db.counts("design"))},
                 {"verification", counts_json(folder.db.counts("verification"))}};
  j["wall_seconds"] = r.wall_seconds;
  if (a.json) {
    std::cout << j.dump(2) << '\n';
    return;
  }
  const auto design = folder.db.counts("design");
  std::cout << "calibrate " << c.name << " in " << folder.dir.string() << " ("
            << workers(r) << (mode.name == "mpi" ? " worker ranks" : " runs at once")
            << "): design " << design.done << "/" << design.total() << " done, " << design.failed << " failed";
  if (r.design.reset_running > 0) std::cout << " (" << r.design.reset_running << " interrupted runs started again)";
  std::cout << "\n  fit: " << analysis["fit"]["runs"] << " runs, R^2 " << fmt(analysis["fit"]["r2"].get<double>(), "%.4f")
            << "\n";
  if (analysis.contains("optimum")) {
    std::cout << "  optimum:";
    for (auto it = analysis["optimum"]["factors"].begin(); it != analysis["optimum"]["factors"].end(); ++it)
      std::cout << ' ' << it.key() << " = " << fmt(it.value().get<double>());
    std::cout << ", predicted " << fmt(analysis["optimum"]["predicted"].get<double>()) << "\n";
  }
  if (r.verification) {
    const auto& v = j["verification"];
    std::cout << "  verification: " << v["done"] << "/" << v["runs"].size() << " done";
    if (v.contains("mean"))
      std::cout << ", mean " << fmt(v["mean"].get<double>()) << " against the target " << fmt(v["target"].get<double>())
                << ", relative error of the mean " << fmt(100 * v["relative_error_of_mean"].get<double>(), "%+.2f")
                << " %";
    std::cout << '\n';
  }
  std::cout << "  " << fmt(r.wall_seconds, "%.1f") << " s; `calbench campaign status " << folder.dir.string()
            << "` lists every run\n";
}

cp::CampaignFolder open_or_create(const Args& a) {
  return cp::is_campaign_folder(a.target) && a.out.empty() ? cp::open_campaign_folder(a.target)
                                                           : cp::create_campaign_folder(a.target, a.out);
}

cp::RunnerOptions runner_options(const Args& a) {
  cp::RunnerOptions o;
  o.jobs = a.jobs;
  o.show_progress = !a.no_progress;
  o.retry_failed = a.retry_failed;
  return o;
}

void run_serial(const Args& a) {
  auto folder = open_or_create(a);
  cp::CampaignLock lock(folder.dir);
  const auto report = cp::calibrate(folder, runner_options(a), cp::run_pending);
  print(a, folder, report, Mode{});
}

#ifdef CALBENCH_HAVE_MPI
void run_mpi(const Args& a, const cp::mpi::Session& session) {
  if (session.rank() != 0) {
    cp::mpi::worker(session);
    return;
  }
  if (a.jobs > 0)
    std::cerr << "calbench calibrate: --jobs is for a run without MPI; each of the " << session.size() - 1
              << " worker ranks runs one run at a time\n";
  cp::mpi::Master master(session);
  try {
    auto folder = open_or_create(a);
    cp::CampaignLock lock(folder.dir);
    const auto report = cp::calibrate(
        folder, runner_options(a),
        [&](cp::CampaignFolder& f, const cp::RunnerOptions& o) { return master.run_pending(f, o); });
    master.stop_workers();
    print(a, folder, report, Mode{"mpi", session.size(), &master.runs_per_rank()});
  } catch (const std::exception& e) {
    // Idle workers are sent home and the error ends rank 0 as usual (status 2 for bad input); with
    // a worker busy nothing can reach it but MPI_Abort, which also ends its simulation.
    if (master.busy() == 0) {
      master.stop_workers();
      throw;
    }
    std::cerr << "calbench: error: " << e.what() << '\n';
    session.abort(dynamic_cast<const std::invalid_argument*>(&e) ? 2 : 1);
  }
}
#endif

void calibrate_command(const Args& a) {
  const auto rank = cp::mpi::launcher_rank();
#ifdef CALBENCH_HAVE_MPI
  if (rank) {
    cp::mpi::Session session;
    if (session.size() > 1) {
      run_mpi(a, session);
    } else {
      run_serial(a);
    }
    return;
  }
#else
  if (rank && *rank != 0) {
    std::cerr << "calbench calibrate: this calbench was built without MPI (CALBENCH_WITH_MPI), so rank " << *rank
              << " leaves the campaign to rank 0, which runs it alone\n";
    return;
  }
#endif
  run_serial(a);
}

void add(CLI::App& root) {
  static Args args;
  auto* cmd = root.add_subcommand(
      "calibrate", "A whole campaign: design runs, fit and optimum, verification runs; on MPI ranks under mpirun");
  cmd->add_option("CAMPAIGN", args.target,
                  "A campaign file (TOML; or an embedded one, e.g. " + std::string(cp::default_campaign_path) +
                      ") or a campaign folder to resume")
      ->required();
  cmd->add_option("--out", args.out, "Campaign folder for a new campaign (default: <name>-campaign)");
  cmd->add_option("--jobs", args.jobs, "Without MPI: runs at once (default: cores / threads per run)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--retry-failed", args.retry_failed, "Run the failed design runs again");
  cmd->add_flag("--no-progress", args.no_progress, "No progress lines on stderr");
  cmd->add_flag("--json", args.json, "Print a JSON summary");
  cmd->footer(
      "Under mpirun -np N (N >= 2), rank 0 keeps the folder and its database and hands one run at a time to each "
      "of the N - 1 worker ranks; the campaign folder must be on a file system all nodes see. A run uses the "
      "campaign's `threads`. Killed at any moment (a rank, the job, the machine), the same command on the folder "
      "finishes the campaign; runs done are not run again.");
  cmd->callback([] { calibrate_command(args); });
}

const CommandRegistration registration{46, add};

}  // namespace
}  // namespace calbench::cli
