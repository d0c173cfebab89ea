// `calbench campaign run|status|analyze|verify`: a calibration campaign as in sections 2.5-3.2 of
// Liu et al. (cotton stalk DEM calibration, open access): the design's runs of a virtual lab test,
// stored in an SQLite database, fitted and optimised to the target, verified at the optimum.
// The campaign file is documented in bench/campaign/campaign.hpp, the folder and the runner in
// bench/campaign/runner.hpp, the database in bench/campaign/database.hpp.
//
// --json keys (a public interface):
//   run      folder, campaign, test, jobs, reset_running, launched, done, failed, wall_seconds,
//            counts {pending, running, done, failed, total}
//   status   folder, campaign, test, response, counts {design: {...}, verification: {...}},
//            mean_wall_seconds (of done runs; null if none), eta_seconds (pending and running runs at
//            cores / threads at once; null if unknown), runs [{run_id, kind, point, point_type,
//            replicate, seed, status, attempts, response, factors {SYMBOL: actual}, coded {SYMBOL: coded},
//            started, finished, wall_seconds, artefacts, error}]
//   analyze  the campaign's analysis JSON (keys in bench/campaign/analysis.hpp): everything of `rsm
//            analyze --json`, plus folder, campaign, run_ids, and with a target optimization and
//            optimum. Stored in the database (campaign.analysis_json) and in analysis.json.
//   verify   folder, campaign, target, optimum {factors, coded, predicted}, runs [{run_id, seed, status,
//            response, relative_error}], done, failed, mean, sd, relative_error_of_mean,
//            mean_absolute_relative_error (relative errors are (Y - target) / target)
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/cli/campaign_json.hpp"
#include "bench/cli/command.hpp"
#include "common/number_text.hpp"

namespace calbench::cli {
namespace {

namespace fs = std::filesystem;
namespace cp = calbench::campaign;
using ojson = nlohmann::ordered_json;

struct Args {
  std::string target;  ///< campaign file or folder
  std::string out;
  int jobs = 0;
  bool json = false;
  bool retry_failed = false;
  bool no_progress = false;
};

std::string fmt(double v, const char* format = "%.6g") { return common::printf_text(format, v); }

ojson named(const cp::Campaign& c, const std::vector<double>& v) {
  ojson j = ojson::object();
  for (std::size_t i = 0; i < c.factors.size(); ++i) j[c.factors[i].symbol] = v[i];
  return j;
}

cp::RunnerOptions runner_options(const Args& a) {
  cp::RunnerOptions o;
  o.jobs = a.jobs;
  o.show_progress = !a.no_progress;
  o.retry_failed = a.retry_failed;
  return o;
}

ojson report_json(const cp::CampaignFolder& f, const cp::RunnerReport& r) {
  return {{"folder", f.dir.string()},     {"campaign", f.campaign.name}, {"test", f.campaign.test},
          {"jobs", r.jobs},               {"reset_running", r.reset_running}, {"launched", r.launched},
          {"done", r.done},               {"failed", r.failed},           {"wall_seconds", r.wall_seconds},
          {"counts", counts_json(r.counts)}};
}

void print_report(const cp::CampaignFolder& f, const cp::RunnerReport& r) {
  std::cout << "campaign " << f.campaign.name << " in " << f.dir.string() << ": " << r.counts.done << "/"
            << r.counts.total() << " runs done, " << r.counts.failed << " failed, " << r.counts.pending
            << " pending; this session ran " << r.launched << " (" << r.done << " done, " << r.failed << " failed) with "
            << r.jobs << " at once in " << fmt(r.wall_seconds, "%.1f") << " s";
  if (r.reset_running > 0) std::cout << "; " << r.reset_running << " interrupted runs were started again";
  std::cout << '\n';
  if (r.counts.failed > 0)
    std::cout << "  see `calbench campaign status " << f.dir.string()
              << "` for the errors; `--retry-failed` runs the failed ones again\n";
}

void run_command(const Args& a) {
  cp::CampaignFolder folder = cp::is_campaign_folder(a.target) && a.out.empty()
                                  ? cp::open_campaign_folder(a.target)
                                  : cp::create_campaign_folder(a.target, a.out);
  cp::CampaignLock lock(folder.dir);
  const auto report = cp::run_pending(folder, runner_options(a));
  if (a.json)
    std::cout << report_json(folder, report).dump(2) << '\n';
  else
    print_report(folder, report);
}

void status_command(const Args& a) {
  const auto folder = cp::open_campaign_folder(a.target);
  const auto& c = folder.campaign;
  const auto runs = folder.db.runs();
  double wall = 0;
  int done = 0;
  for (const auto& r : runs)
    if (r.status == "done") {
      wall += r.wall_seconds;
      ++done;
    }
  const auto all = folder.db.counts();
  const int jobs = std::max(1, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) / c.threads);
  // Plain doubles behind a flag: GCC 12 warned -Wmaybe-uninitialized on the std::optional form.
  const bool timed = done > 0;
  const double mean_wall = timed ? wall / done : 0.0;
  const double eta = mean_wall * (all.pending + all.running) / jobs;
  if (a.json) {
    ojson j{{"folder", folder.dir.string()}, {"campaign", c.name}, {"test", c.test}, {"response", c.response}};
    j["counts"] = {{"design", counts_json(folder.db.counts("design"))},
                   {"verification", counts_json(folder.db.counts("verification"))}};
    j["mean_wall_seconds"] = timed ? ojson(mean_wall) : ojson(nullptr);
    j["eta_seconds"] = timed ? ojson(eta) : ojson(nullptr);
    auto list = ojson::array();
    for (const auto& r : runs)
      list.push_back({{"run_id", r.run_id},
                      {"kind", r.kind},
                      {"point", r.point},
                      {"point_type", r.point_type},
                      {"replicate", r.replicate},
                      {"seed", r.seed},
                      {"status", r.status},
                      {"attempts", r.attempts},
                      {"response", r.response ? ojson(*r.response) : ojson(nullptr)},
                      {"factors", named(c, r.actual)},
                      {"coded", named(c, r.coded)},
                      {"started", r.started},
                      {"finished", r.finished},
                      {"wall_seconds", r.wall_seconds},
                      {"artefacts", r.artefacts},
                      {"error", r.error}});
    j["runs"] = list;
    std::cout << j.dump(2) << '\n';
    return;
  }
  for (const char* kind : {"design", "verification"}) {
    const auto k = folder.db.counts(kind);
    if (k.total() == 0) continue;
    std::cout << kind << " runs: " << k.done << "/" << k.total() << " done, " << k.failed << " failed, " << k.running
              << " running, " << k.pending << " pending\n";
  }
  if (timed) {
    std::cout << "mean wall time per run " << fmt(mean_wall, "%.1f") << " s";
    if (all.pending + all.running > 0)
      std::cout << "; about " << fmt(eta, "%.0f") << " s left at " << jobs << " runs at once";
    std::cout << '\n';
  }
  for (const auto& r : runs)
    if (r.status == "failed")
      std::cout << "  run " << r.run_id << " failed (" << r.artefacts << "): " << r.error.substr(0, 400) << '\n';
}

void analyze_command(const Args& a) {
  auto folder = cp::open_campaign_folder(a.target);
  const auto stored = cp::store_analysis(folder);
  const auto& ca = stored.analysis;
  if (a.json) {
    std::cout << stored.json.dump(2) << '\n';
    return;
  }
  const auto& an = ca.analysis;
  std::cout << "Response " << an.response << " of " << folder.campaign.name << ": " << an.fit.runs
            << " done design runs, " << folder.campaign.model_name << " model\n\nANOVA\n";
  for (const auto& row : an.anova) {
    std::cout << "  " << row.source << std::string(row.source.size() < 14 ? 14 - row.source.size() : 1, ' ')
              << "SS " << fmt(row.ss) << "  df " << row.df;
    if (row.f) std::cout << "  F " << fmt(*row.f);
    if (row.p) std::cout << "  p " << fmt(*row.p, "%.4f");
    std::cout << '\n';
  }
  std::cout << "R^2 " << fmt(an.fit.r2, "%.4f") << ", adj " << fmt(an.fit.r2_adj, "%.4f") << ", pred "
            << fmt(an.fit.r2_pred, "%.4f") << ", C.V. " << fmt(an.fit.cv_percent, "%.2f") << " %, adeq precision "
            << fmt(an.fit.adeq_precision, "%.2f") << '\n';
  if (!an.eliminated.empty()) {
    std::cout << "Eliminated:";
    for (const auto& e : an.eliminated) std::cout << ' ' << e;
    std::cout << '\n';
  }
  std::cout << "Coded:  " << an.coded_model.equation(an.response, 6) << "\nActual: "
            << an.actual_model.equation(an.response, 6) << '\n';
  if (ca.optimized) {
    const auto& best = ca.optimum.solutions.front();
    std::cout << "\nOptimum for " << an.response << " = " << fmt(ca.problem.goals[0].target) << ":";
    for (std::size_t i = 0; i < ca.problem.factors.size(); ++i)
      std::cout << ' ' << ca.problem.factors[i].name << " = " << fmt(best.actual(static_cast<Eigen::Index>(i)));
    std::cout << ", predicted " << fmt(best.predicted(0)) << ", D = " << fmt(best.desirability, "%.4f") << '\n';
    if (ca.optimum.optimal_set.is_surface)
      std::cout << "  (one point of a " << ca.optimum.optimal_set.dimension
                << "-D set of equally good settings; see --json optimization.surface)\n";
  }
  std::cout << "wrote " << (folder.dir / "analysis.json").string() << '\n';
}

void verify_command(const Args& a) {
  auto folder = cp::open_campaign_folder(a.target);
  const auto& c = folder.campaign;
  if (!c.target) throw InputError(folder.dir.string() + ": the campaign has no [target] to verify against");
  const auto stored = folder.db.analysis_json();
  if (!stored)
    throw InputError(folder.dir.string() + ": no analysis yet; run `calbench campaign analyze " +
                     folder.dir.string() + "` first");
  const auto analysis = nlohmann::json::parse(*stored);
  if (!analysis.contains("optimum")) throw InputError(folder.dir.string() + ": the stored analysis has no optimum");
  Eigen::VectorXd coded(static_cast<Eigen::Index>(c.factors.size()));
  for (std::size_t i = 0; i < c.factors.size(); ++i)
    coded(static_cast<Eigen::Index>(i)) = analysis["optimum"]["coded"].at(c.factors[i].symbol).get<double>();

  cp::CampaignLock lock(folder.dir);
  const auto existing = folder.db.runs("verification");
  if (existing.empty()) {
    folder.db.insert_runs(cp::verification_rows(c, coded));
  } else {
    // Runs from an earlier verify: resumed, as long as they are at this optimum.
    for (std::size_t i = 0; i < c.factors.size(); ++i)
      if (std::abs(existing.front().coded[i] - coded(static_cast<Eigen::Index>(i))) > 1e-9)
        throw InputError(folder.dir.string() + ": the verification runs in the database are at another optimum than "
                         "the last analysis (it was run again); start a new campaign folder to verify the new one");
  }
  cp::run_pending(folder, runner_options(a));

  const double target = *c.target;
  ojson j{{"folder", folder.dir.string()}, {"campaign", c.name}};
  j.update(verification_json(folder, analysis));
  if (a.json) {
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << "Verification of " << c.name << " at the optimum";
  for (auto it = j["optimum"]["factors"].begin(); it != j["optimum"]["factors"].end(); ++it)
    std::cout << ' ' << it.key() << " = " << fmt(it.value().get<double>());
  std::cout << " (predicted " << fmt(j["optimum"]["predicted"].get<double>()) << "), target " << fmt(target) << '\n';
  for (const auto& r : j["runs"]) {
    std::cout << "  run " << r["run_id"].get<int>() << ": ";
    if (r["response"].is_null())
      std::cout << r["status"].get<std::string>() << '\n';
    else
      std::cout << fmt(r["response"].get<double>()) << ", relative error "
                << fmt(100 * r["relative_error"].get<double>(), "%+.2f") << " %\n";
  }
  if (j.contains("mean"))
    std::cout << "mean " << fmt(j["mean"].get<double>()) << ", relative error of the mean "
              << fmt(100 * j["relative_error_of_mean"].get<double>(), "%+.2f") << " %, mean |relative error| "
              << fmt(100 * j["mean_absolute_relative_error"].get<double>(), "%.2f") << " %\n";
}

void add(CLI::App& root) {
  auto& camp = group(root, "campaign", "Calibration campaigns: a design of lab-test runs in an SQLite database");
  camp.require_subcommand(1);
  static Args run_args, status_args, analyze_args, verify_args;

  auto* run = camp.add_subcommand("run", "Start a campaign from a file, or resume a campaign folder");
  run->add_option("CAMPAIGN", run_args.target,
                  "A campaign file (TOML; or an embedded one, e.g. " + std::string(cp::default_campaign_path) +
                      ") or a campaign folder to resume")
      ->required();
  run->add_option("--out", run_args.out, "Campaign folder for a new campaign (default: <name>-campaign)");
  run->add_option("--jobs", run_args.jobs, "Runs at once (default: cores / threads per run)")->check(CLI::Range(1, 256));
  run->add_flag("--retry-failed", run_args.retry_failed, "Run the failed runs again");
  run->add_flag("--no-progress", run_args.no_progress, "No progress line on stderr");
  run->add_flag("--json", run_args.json, "Print a JSON summary");
  run->footer("Each run is a child `calbench run TEST --json --out DIR/runs/run_NNNN ...`; killing the runner at "
              "any moment and running this command on the folder again finishes the campaign without redoing "
              "finished runs.");
  run->callback([] { run_command(run_args); });

  auto* status = camp.add_subcommand("status", "Progress of a campaign folder: done, failed, pending, time left");
  status->add_option("DIR", status_args.target, "The campaign folder")->required();
  status->add_flag("--json", status_args.json, "Print JSON, with every run");
  status->callback([] { status_command(status_args); });

  auto* analyze = camp.add_subcommand("analyze", "Response surface, ANOVA and optimum to the target of the done runs");
  analyze->add_option("DIR", analyze_args.target, "The campaign folder")->required();
  analyze->add_flag("--json", analyze_args.json, "Print JSON");
  analyze->callback([] { analyze_command(analyze_args); });

  auto* verify = camp.add_subcommand("verify", "Runs at the analysed optimum, with relative errors to the target");
  verify->add_option("DIR", verify_args.target, "The campaign folder")->required();
  verify->add_option("--jobs", verify_args.jobs, "Runs at once (default: cores / threads per run)")
      ->check(CLI::Range(1, 256));
  verify->add_flag("--no-progress", verify_args.no_progress, "No progress line on stderr");
  verify->add_flag("--json", verify_args.json, "Print JSON");
  verify->callback([] { verify_command(verify_args); });
}

const CommandRegistration registration{45, add};

}  // namespace
}  // namespace calbench::cli
