// `calbench calibrate` without MPI (any build): the whole campaign in one command, equal to
// `campaign run`, `campaign analyze` and `campaign verify` done by hand, and a second call on the
// finished folder running nothing. The campaign is the immersion density at its quick fidelity,
// a few seconds a run.
#include <catch2/catch.hpp>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "bench/campaign/mpi/mpi_runner.hpp"

#include "bench/campaign/database.hpp"
#include "bench/io/files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

namespace cp = calbench::campaign;
namespace fs = std::filesystem;
using calbench::test::run_calbench;

namespace {

calbench::test::SmallCampaign tiny_campaign() {
  calbench::test::SmallCampaign c;
  c.name = "tiny_calibrate";
  c.response_name = false;
  c.seed = 3;
  c.target = true;
  c.verification_seed = 900;
  return c;
}

}  // namespace

TEST_CASE("calbench calibrate stores what campaign run, analyze and verify store, and a second call runs nothing",
          "[cli]") {
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "tiny.toml";
  calbench::test::write_small_campaign(file, tiny_campaign());
  const auto one = tmp.path / "one", steps = tmp.path / "steps";

  const auto c = run_calbench("calibrate \"" + file.string() + "\" --out \"" + one.string() + "\" --json --no-progress");
  INFO(c.err);
  REQUIRE(c.status == 0);
  for (const std::string& step : {"campaign run \"" + file.string() + "\" --out \"" + steps.string() + "\" --no-progress",
                                 "campaign analyze \"" + steps.string() + "\"",
                                 "campaign verify \"" + steps.string() + "\" --no-progress"}) {
    const auto r = run_calbench(step);
    INFO(step << "\n" << r.err);
    REQUIRE(r.status == 0);
  }

  const auto j = nlohmann::json::parse(c.out);
  CHECK(j["mode"] == "serial");
  CHECK(j["runs_per_rank"].is_null());
  CHECK(j["design"]["done"].get<int>() == 5);
  CHECK(j["counts"]["design"]["done"].get<int>() == 5);
  CHECK(j["counts"]["verification"]["done"].get<int>() == 2);
  CHECK(j["analysis"]["fit"]["runs"].get<int>() == 5);

  const auto a = cp::Database::open(one / "campaign.sqlite"), b = cp::Database::open(steps / "campaign.sqlite");
  const auto ra = a.runs(), rb = b.runs();
  REQUIRE(ra.size() == 7);
  REQUIRE(rb.size() == 7);
  for (std::size_t i = 0; i < ra.size(); ++i) {
    INFO("run " << ra[i].run_id << " (" << ra[i].kind << ")");
    CHECK(ra[i].kind == rb[i].kind);
    CHECK(ra[i].status == "done");
    CHECK(ra[i].seed == rb[i].seed);
    CHECK(ra[i].actual == rb[i].actual);
    CHECK(ra[i].response == rb[i].response);
    CHECK(calbench::test::comparable_result(ra[i].result_json, one) == calbench::test::comparable_result(rb[i].result_json, steps));
  }
  const auto aa = nlohmann::json::parse(*a.analysis_json()), ab = nlohmann::json::parse(*b.analysis_json());
  CHECK(aa["coefficients"] == ab["coefficients"]);
  CHECK(aa["optimum"] == ab["optimum"]);
  CHECK(fs::exists(one / "analysis.json"));
  // calibrate stores the analysis in this process, with the function `campaign analyze` uses: the
  // command finds the same bytes in analysis.json and the database.
  const std::string stored = calbench::io::read_file(one / "analysis.json");
  const auto re = run_calbench("campaign analyze \"" + one.string() + "\" --json");
  REQUIRE(re.status == 0);
  CHECK(re.out == stored);
  CHECK(*a.analysis_json() == nlohmann::ordered_json::parse(stored).dump());

  // The verification summary is `campaign verify --json`'s.
  const auto v = run_calbench("campaign verify \"" + one.string() + "\" --json --no-progress");
  REQUIRE(v.status == 0);
  const auto vj = nlohmann::json::parse(v.out);
  for (const char* key : {"target", "optimum", "runs", "done", "failed", "mean", "sd", "relative_error_of_mean",
                          "mean_absolute_relative_error"}) {
    INFO(key);
    CHECK(j["verification"][key] == vj[key]);
  }

  const auto again = run_calbench("calibrate \"" + one.string() + "\" --json --no-progress");
  INFO(again.err);
  REQUIRE(again.status == 0);
  const auto g = nlohmann::json::parse(again.out);
  CHECK(g["design"]["launched"].get<int>() == 0);
  CHECK(g["verification"]["session"]["launched"].get<int>() == 0);
  CHECK(g["analysis"]["optimum"] == j["analysis"]["optimum"]);
  CHECK(cp::Database::open(one / "campaign.sqlite").runs().size() == 7);
}

TEST_CASE("calbench calibrate of a missing campaign file is an input error naming it", "[cli]") {
  calbench::test::TemporaryFolder tmp;
  const auto r = run_calbench("calibrate \"" + (tmp.path / "nope.toml").string() + "\"");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("nope.toml"));
}

TEST_CASE("The MPI rank is read from the launcher's environment: Open MPI first, then PMIx, then PMI", "[unit]") {
  namespace mpi = calbench::campaign::mpi;
  const char* names[] = {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"};
  std::vector<std::optional<std::string>> saved;
  for (const char* n : names) {
    const char* v = std::getenv(n);
    saved.push_back(v ? std::optional<std::string>(v) : std::nullopt);
    ::unsetenv(n);
  }
  CHECK(!mpi::launcher_rank());  // not under a launcher: the serial runner
  ::setenv("PMI_RANK", "4", 1);
  CHECK(mpi::launcher_rank() == 4);
  ::setenv("PMIX_RANK", "2", 1);
  CHECK(mpi::launcher_rank() == 2);
  ::setenv("OMPI_COMM_WORLD_RANK", "0", 1);
  CHECK(mpi::launcher_rank() == 0);
  ::setenv("OMPI_COMM_WORLD_RANK", "", 1);  // empty: not set
  CHECK(mpi::launcher_rank() == 2);
  for (std::size_t i = 0; i < saved.size(); ++i) {
    if (saved[i])
      ::setenv(names[i], saved[i]->c_str(), 1);
    else
      ::unsetenv(names[i]);
  }
}
