// `calbench campaign` end to end on the cheapest lab test (the immersion half of `calbench run
// density`, a few seconds a run), with a tiny design: a real SIGKILL of the runner and a resume,
// then the analysis and the verification runs.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "bench/campaign/database.hpp"
#include "bench/io/files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

extern char** environ;

namespace cp = calbench::campaign;
using calbench::test::run_calbench;

namespace {

// The tests' small campaign (tests/support/small_campaign.hpp) with `center_points` centre runs.
std::string tiny_campaign(int center_points, bool target = false) {
  calbench::test::SmallCampaign c;
  c.name = "tiny";
  c.center_points = center_points;
  c.target = target;
  return calbench::test::small_campaign_toml(c);
}

struct Snapshot {
  std::string status, started, finished;
  int attempts = 0;
};

std::map<int, Snapshot> snapshot(const std::filesystem::path& db_file) {
  std::map<int, Snapshot> out;
  for (const auto& r : cp::Database::open(db_file).runs()) out[r.run_id] = {r.status, r.started, r.finished, r.attempts};
  return out;
}

std::string integrity(const std::filesystem::path& db_file) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr);
  std::string result = sqlite3_step(st) == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0)) : "";
  sqlite3_finalize(st);
  sqlite3_close(db);
  return result;
}

}  // namespace

TEST_CASE("A campaign runner killed with SIGKILL mid-run is resumed without redoing finished runs", "[cli]") {
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "tiny.toml";
  calbench::io::write_file_atomically(file, tiny_campaign(2));
  const auto dir = tmp.path / "camp";
  const auto db_file = dir / "campaign.sqlite";

  // The runner as a child of the test, so it can be killed like a user's Ctrl-\ or an OOM kill.
  std::vector<std::string> args{CALBENCH_EXE, "campaign", "run", file.string(), "--out", dir.string(), "--jobs", "2",
                                "--no-progress"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t runner = 0;
  REQUIRE(posix_spawn(&runner, CALBENCH_EXE, &actions, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&actions);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  int done_before = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!std::filesystem::exists(db_file)) continue;
    done_before = cp::Database::open(db_file).counts().done;
    if (done_before >= 1) break;
  }
  ::kill(runner, SIGKILL);
  int status = 0;
  ::waitpid(runner, &status, 0);
  REQUIRE(done_before >= 1);

  const auto before = snapshot(db_file);
  const int total = 6;  // 2^2 corners + 2 centre points
  REQUIRE(static_cast<int>(before.size()) == total);
  int running_before = 0, finished_before = 0;
  for (const auto& [id, s] : before) {
    running_before += s.status == "running";
    finished_before += s.status == "done" || s.status == "failed";
  }
  INFO("rows done or failed at the kill: " << finished_before << ", running: " << running_before);

  const auto resumed = run_calbench("campaign run \"" + dir.string() + "\" --json --no-progress");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  const auto j = nlohmann::json::parse(resumed.out);
  CHECK(j["reset_running"].get<int>() == running_before);
  CHECK(j["launched"].get<int>() == total - finished_before);
  CHECK(j["counts"]["done"].get<int>() == total);

  const auto after = snapshot(db_file);
  CHECK(integrity(db_file) == "ok");
  int attempts = 0;
  for (const auto& [id, s] : after) {
    INFO("run " << id);
    CHECK(s.status == "done");
    attempts += s.attempts;
    const auto& b = before.at(id);
    if (b.status == "done") {  // finished before the kill: not run again
      CHECK(s.attempts == 1);
      CHECK(s.started == b.started);
      CHECK(s.finished == b.finished);
    } else if (b.status == "running") {  // interrupted: run once more
      CHECK(s.attempts == 2);
    } else {
      CHECK(s.attempts == 1);
    }
  }
  CHECK(attempts == total + running_before);

  // The stored response is the run's own result file's, and the resumed folder is complete.
  for (const auto& r : cp::Database::open(db_file).runs()) {
    const auto result = nlohmann::json::parse(calbench::io::read_file(dir / r.artefacts / "result.json"));
    CHECK(r.response == Approx(result["difference"].get<double>()));
    CHECK(result["inputs"]["stalk"]["density"].get<double>() == Approx(r.actual[0]));
    CHECK(result["seed"].get<std::uint64_t>() == r.seed);
  }
  const auto st = run_calbench("campaign status \"" + dir.string() + "\" --json");
  REQUIRE(st.status == 0);
  CHECK(nlohmann::json::parse(st.out)["counts"]["design"]["done"].get<int>() == total);
}

TEST_CASE("campaign analyze fits the stored runs and verify runs at its optimum with relative errors", "[cli]") {
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "tiny.toml";
  calbench::io::write_file_atomically(file, tiny_campaign(1, true));
  const auto dir = tmp.path / "camp";
  const auto run = run_calbench("campaign run \"" + file.string() + "\" --out \"" + dir.string() + "\" --json --no-progress");
  INFO(run.err);
  REQUIRE(run.status == 0);

  const auto an = run_calbench("campaign analyze \"" + dir.string() + "\" --json");
  INFO(an.err);
  REQUIRE(an.status == 0);
  const auto a = nlohmann::json::parse(an.out);

  // The fit is ordinary least squares of the database's responses on the coded settings.
  const auto runs = cp::Database::open(dir / "campaign.sqlite").runs("design");
  REQUIRE(runs.size() == 5);
  Eigen::MatrixXd X(5, 3);
  Eigen::VectorXd y(5);
  for (int i = 0; i < 5; ++i) {
    X(i, 0) = 1;
    X(i, 1) = runs[static_cast<std::size_t>(i)].coded[0];
    X(i, 2) = runs[static_cast<std::size_t>(i)].coded[1];
    y(i) = *runs[static_cast<std::size_t>(i)].response;
  }
  const Eigen::VectorXd b = X.colPivHouseholderQr().solve(y);
  CHECK(a["coefficients"]["coded"]["A"].get<double>() == Approx(b(1)).margin(1e-9));
  CHECK(a["coefficients"]["coded"]["B"].get<double>() == Approx(b(2)).margin(1e-9));
  CHECK(a["coefficients"]["actual"]["A"].get<double>() == Approx(b(1) / 25.0).margin(1e-9));
  CHECK(a["fit"]["runs"].get<int>() == 5);
  REQUIRE(a.contains("optimum"));
  const double A = a["optimum"]["factors"]["A"].get<double>(), B = a["optimum"]["factors"]["B"].get<double>();
  CHECK(A >= 300 - 1e-9);
  CHECK(A <= 350 + 1e-9);
  CHECK(B >= 7000 - 1e-9);
  CHECK(B <= 8000 + 1e-9);
  // The optimum's prediction is the fitted plane's there.
  const double predicted = b(0) + b(1) * (A - 325) / 25 + b(2) * (B - 7500) / 500;
  CHECK(a["optimum"]["predicted"].get<double>() == Approx(predicted).margin(1e-6));
  CHECK(std::filesystem::exists(dir / "analysis.json"));

  const auto ver = run_calbench("campaign verify \"" + dir.string() + "\" --json --no-progress");
  INFO(ver.err);
  REQUIRE(ver.status == 0);
  const auto v = nlohmann::json::parse(ver.out);
  REQUIRE(v["runs"].size() == 2);
  CHECK(v["done"].get<int>() == 2);
  double sum = 0;
  for (const auto& r : v["runs"]) {
    const double yr = r["response"].get<double>();
    sum += yr;
    CHECK(r["relative_error"].get<double>() == Approx((yr - 10.0) / 10.0));
  }
  CHECK(v["mean"].get<double>() == Approx(sum / 2));
  const auto vruns = cp::Database::open(dir / "campaign.sqlite").runs("verification");
  REQUIRE(vruns.size() == 2);
  CHECK(vruns[0].seed == 500);
  CHECK(vruns[1].seed == 501);
  CHECK(vruns[0].actual[0] == Approx(A));
  CHECK(vruns[1].actual[1] == Approx(B));

  // Verifying again reuses the finished runs rather than adding more.
  const auto again = run_calbench("campaign verify \"" + dir.string() + "\" --json --no-progress");
  REQUIRE(again.status == 0);
  CHECK(cp::Database::open(dir / "campaign.sqlite").runs("verification").size() == 2);
}

TEST_CASE("A campaign whose factor key the lab test does not know stops at the first run with exit status 2", "[cli]") {
  calbench::test::TemporaryFolder tmp;
  std::string text = tiny_campaign(0);
  text.replace(text.find("material.plate_density"), 22, "material.plate_densty");
  calbench::io::write_file_atomically(tmp.path / "bad.toml", text);
  const auto r = run_calbench("campaign run \"" + (tmp.path / "bad.toml").string() + "\" --out \"" +
                              (tmp.path / "camp").string() + "\" --jobs 1 --no-progress");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("plate_densty") && Catch::Contains("rejected its input"));
  const auto counts = cp::Database::open(tmp.path / "camp" / "campaign.sqlite").counts();
  CHECK(counts.failed == 1);
  CHECK(counts.pending == 3);
}

TEST_CASE("Once a run of the campaign is done, a run its lab test rejects is one failed run, not the end", "[cli]") {
  calbench::test::TemporaryFolder tmp;
  std::string text = tiny_campaign(1);
  // The test accepts plate densities up to 1e5 kg/m^3: the runs at B = +1 are rejected, the others not.
  text.replace(text.find("high = 8000"), 11, "high = 100002");
  calbench::io::write_file_atomically(tmp.path / "half.toml", text);
  const auto r = run_calbench("campaign run \"" + (tmp.path / "half.toml").string() + "\" --out \"" +
                              (tmp.path / "camp").string() + "\" --jobs 1 --json --no-progress");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto runs = cp::Database::open(tmp.path / "camp" / "campaign.sqlite").runs();
  REQUIRE(runs.size() == 5);
  for (const auto& run : runs) {
    INFO("run " << run.run_id << " B = " << run.actual[1]);
    CHECK(run.status == (run.coded[1] > 0.5 ? "failed" : "done"));
    if (run.status == "failed") CHECK_THAT(run.error, Catch::Contains("exit status 2") && Catch::Contains("plate_density"));
  }
}
