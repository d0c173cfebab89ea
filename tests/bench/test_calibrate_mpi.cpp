// `mpirun -np 3 calbench calibrate` on the cheapest lab test (the immersion half of
// `calbench run density` at its quick fidelity, a few seconds a run): the same database as the
// serial command, a worker rank killed for real and the campaign finished by the same command, and
// a bad campaign file ending every rank. Only in builds with MPI (CALBENCH_WITH_MPI); each test
// says so and passes if mpirun is not on PATH.
#ifdef CALBENCH_HAVE_MPI
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/campaign/database.hpp"
#include "bench/io/files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

extern char** environ;

namespace cp = calbench::campaign;
namespace fs = std::filesystem;
using calbench::test::run_calbench;

namespace {

// 2^2 factorial + 1 centre run of the immersion density; with a target, 2 verification runs.
calbench::test::SmallCampaign tiny_campaign(bool with_target) {
  calbench::test::SmallCampaign c;
  c.name = "tiny_mpi";
  c.response_name = false;
  c.seed = 11;
  c.target = with_target;
  c.verification_seed = 700;
  return c;
}

std::string mpirun_path() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / "mpirun").c_str(), X_OK) == 0) return (fs::path(dir) / "mpirun").string();
  return {};
}

// --bind-to none: a rank bound to one core would bind its simulations' OpenMP threads there too.
std::vector<std::string> mpirun_arguments(const std::string& mpirun, int ranks) {
  return {mpirun, "--allow-run-as-root", "--oversubscribe", "--bind-to", "none", "-np", std::to_string(ranks)};
}

std::string mpirun_command(const std::string& mpirun, int ranks) {
  std::string s;
  for (const auto& a : mpirun_arguments(mpirun, ranks)) s.append(a).append(" ");
  return s;
}

// Runs `mpirun -np N calbench ARGS` through the shell.
calbench::test::CommandResult run_mpi(const std::string& mpirun, int ranks, const std::string& arguments) {
  calbench::test::CommandOptions options;
  options.launcher = mpirun_command(mpirun, ranks);
  return calbench::test::run_calbench(arguments, options);
}

std::map<std::string, int> statuses(const std::vector<cp::RunRow>& rows) {
  std::map<std::string, int> m;
  for (const auto& r : rows) ++m[r.status];
  return m;
}

// Process ids whose parent is `parent`.
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...; comm may hold spaces, so read after the last ')'.
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

// The process of MPI rank `rank` among mpirun's children (Open MPI puts the rank in its environment).
pid_t rank_process(pid_t mpirun, int rank) {
  const std::string wanted = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (pid_t p : children_of(mpirun)) {
    std::ifstream env("/proc/" + std::to_string(p) + "/environ", std::ios::binary);
    std::string var;
    while (std::getline(env, var, '\0'))
      if (var == wanted) return p;
  }
  return 0;
}

bool lock_is_free(const fs::path& dir) {
  const int fd = ::open((dir / "campaign.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

}  // namespace

TEST_CASE("mpirun -np 3 calbench calibrate leaves the same runs, fit, optimum and verification as the serial command",
          "[cli]") {
  const std::string mpirun = mpirun_path();
  if (mpirun.empty()) {
    WARN("mpirun is not on PATH: the MPI campaign test is skipped");
    return;
  }
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "tiny.toml";
  calbench::test::write_small_campaign(file, tiny_campaign(true));
  const auto serial_dir = tmp.path / "serial", mpi_dir = tmp.path / "mpi";

  const auto serial = run_calbench("calibrate \"" + file.string() + "\" --out \"" + serial_dir.string() +
                                   "\" --json --no-progress");
  INFO(serial.err);
  REQUIRE(serial.status == 0);
  const auto mpi = run_mpi(mpirun, 3, "calibrate \"" + file.string() + "\" --out \"" + mpi_dir.string() +
                                          "\" --json --no-progress");
  INFO(mpi.err);
  REQUIRE(mpi.status == 0);

  const auto s = nlohmann::json::parse(serial.out), m = nlohmann::json::parse(mpi.out);
  CHECK(s["mode"] == "serial");
  CHECK(m["mode"] == "mpi");
  CHECK(m["ranks"].get<int>() == 3);
  CHECK(m["workers"].get<int>() == 2);
  const auto per_rank = m["runs_per_rank"].get<std::vector<int>>();
  REQUIRE(per_rank.size() == 3);
  CHECK(per_rank[0] == 0);  // rank 0 runs nothing itself
  CHECK(per_rank[1] + per_rank[2] == 5 + 2);
  CHECK(m["design"]["done"].get<int>() == 5);
  CHECK(m["verification"]["done"].get<int>() == 2);

  const auto a = cp::Database::open(serial_dir / "campaign.sqlite");
  const auto b = cp::Database::open(mpi_dir / "campaign.sqlite");
  const auto ra = a.runs(), rb = b.runs();
  REQUIRE(ra.size() == 7);
  REQUIRE(rb.size() == ra.size());
  CHECK(statuses(ra) == std::map<std::string, int>{{"done", 7}});
  for (std::size_t i = 0; i < ra.size(); ++i) {
    const auto &x = ra[i], &y = rb[i];
    INFO("run " << x.run_id << " (" << x.kind << ")");
    CHECK(y.run_id == x.run_id);
    CHECK(y.kind == x.kind);
    CHECK(y.point == x.point);
    CHECK(y.run_order == x.run_order);
    CHECK(y.point_type == x.point_type);
    CHECK(y.replicate == x.replicate);
    CHECK(y.coded == x.coded);
    CHECK(y.actual == x.actual);
    CHECK(y.seed == x.seed);
    CHECK(y.status == x.status);
    CHECK(y.attempts == 1);
    REQUIRE(x.response);
    REQUIRE(y.response);
    CHECK(*y.response == *x.response);  // bit for bit: same seed, same child command
    CHECK(calbench::test::comparable_result(y.result_json, mpi_dir) == calbench::test::comparable_result(x.result_json, serial_dir));
    CHECK(y.artefacts == x.artefacts);
    CHECK(y.version == x.version);
    CHECK(y.error == x.error);
    CHECK(fs::exists(mpi_dir / y.artefacts / "result.json"));
  }
  // The stored analyses: the same fit and the same optimum, so the verification runs are at one point.
  const auto aa = nlohmann::json::parse(*a.analysis_json()), ab = nlohmann::json::parse(*b.analysis_json());
  CHECK(ab["coefficients"] == aa["coefficients"]);
  CHECK(ab["anova"] == aa["anova"]);
  CHECK(ab["optimum"] == aa["optimum"]);
  CHECK(m["verification"]["mean"].get<double>() == s["verification"]["mean"].get<double>());
  CHECK(m["verification"]["optimum"] == s["verification"]["optimum"]);
}

TEST_CASE("A worker rank killed with SIGKILL loses only its current run and the same mpirun command finishes the campaign",
          "[cli]") {
  const std::string mpirun = mpirun_path();
  if (mpirun.empty()) {
    WARN("mpirun is not on PATH: the killed-rank test is skipped");
    return;
  }
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "tiny.toml";
  calbench::test::write_small_campaign(file, tiny_campaign(true));
  const auto dir = tmp.path / "camp";
  const auto db_file = dir / "campaign.sqlite";

  std::vector<std::string> args = mpirun_arguments(mpirun, 3);
  for (const std::string& a : {std::string(CALBENCH_EXE), std::string("calibrate"), file.string(),
                              std::string("--out"), dir.string(), std::string("--no-progress")})
    args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t job = 0;
  REQUIRE(posix_spawn(&job, mpirun.c_str(), &actions, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&actions);

  // Wait until a run is done and worker rank 1 is in the middle of its next one (a child running).
  pid_t victim = 0;
  int done_at_kill = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!fs::exists(db_file)) continue;
    done_at_kill = cp::Database::open(db_file).counts().done;
    if (done_at_kill < 1) continue;
    const pid_t worker = rank_process(job, 1);
    if (worker != 0 && !children_of(worker).empty()) {
      victim = worker;
      break;
    }
  }
  if (victim != 0) ::kill(victim, SIGKILL);
  // Open MPI ends the job when a rank dies; the test gives it a minute.
  int status = 0;
  bool ended = false;
  for (int i = 0; i < 600 && !ended; ++i) {
    ended = ::waitpid(job, &status, WNOHANG) == job;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!ended) {
    ::kill(job, SIGTERM);
    ::waitpid(job, &status, 0);
  }
  REQUIRE(victim != 0);
  CHECK(ended);
  CHECK(!(WIFEXITED(status) && WEXITSTATUS(status) == 0));  // the job did not finish by itself
  for (int i = 0; i < 100 && !lock_is_free(dir); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));

  std::map<int, cp::RunRow> before;
  for (auto& r : cp::Database::open(db_file).runs()) before[r.run_id] = r;
  int running_before = 0, finished_before = 0;
  for (const auto& [id, r] : before) {
    running_before += r.status == "running";
    finished_before += r.status == "done" || r.status == "failed";
  }
  INFO("done at the kill: " << done_at_kill << "; rows finished " << finished_before << ", running " << running_before);
  CHECK(running_before >= 1);  // at least the killed worker's run
  CHECK(finished_before >= 1);

  const auto resumed = run_mpi(mpirun, 3, "calibrate \"" + dir.string() + "\" --json --no-progress");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  const auto j = nlohmann::json::parse(resumed.out);
  CHECK(j["mode"] == "mpi");
  const bool killed_in_design = before.size() == 5;  // verification rows are added after the design
  if (killed_in_design) {
    CHECK(j["design"]["reset_running"].get<int>() == running_before);
    CHECK(j["design"]["launched"].get<int>() == 5 - finished_before);
  }
  CHECK(j["counts"]["design"]["done"].get<int>() == 5);
  CHECK(j["counts"]["verification"]["done"].get<int>() == 2);

  const auto db = cp::Database::open(db_file);
  int attempts = 0;
  for (const auto& r : db.runs()) {
    INFO("run " << r.run_id);
    CHECK(r.status == "done");
    attempts += r.attempts;
    const auto it = before.find(r.run_id);
    if (it == before.end()) {
      CHECK(r.attempts == 1);
    } else if (it->second.status == "done") {  // finished before the kill: never run again
      CHECK(r.attempts == 1);
      CHECK(r.started == it->second.started);
      CHECK(r.finished == it->second.finished);
      CHECK(r.response == it->second.response);
    } else if (it->second.status == "running") {  // lost with the job: run once more
      CHECK(r.attempts == 2);
    } else {
      CHECK(r.attempts == 1);
    }
    // The stored response is the run's own result file's: nothing half-written from the killed attempt.
    const auto result = nlohmann::json::parse(calbench::io::read_file(dir / r.artefacts / "result.json"));
    CHECK(*r.response == result["difference"].get<double>());
    CHECK(result["seed"].get<std::uint64_t>() == r.seed);
  }
  CHECK(attempts == 7 + running_before);
}

TEST_CASE("mpirun calbench calibrate of a missing campaign file ends every rank with exit status 2", "[cli]") {
  const std::string mpirun = mpirun_path();
  if (mpirun.empty()) {
    WARN("mpirun is not on PATH: the MPI input-error test is skipped");
    return;
  }
  calbench::test::TemporaryFolder tmp;
  const auto r = run_mpi(mpirun, 3, "calibrate \"" + (tmp.path / "nope.toml").string() + "\" --no-progress");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("nope.toml") && Catch::Contains("no such campaign file"));
}

#endif
