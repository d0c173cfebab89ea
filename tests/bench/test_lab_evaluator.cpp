// The lab-test evaluator on a stand-in program (a shell script that answers as `calbench run`
// would), and the campaign runner on analytic evaluators: its database bookkeeping, resume and
// analysis through the evaluator interface, with answers known in closed form.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/distributed.hpp"
#include "bench/campaign/lab_evaluator.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/io/files.hpp"
#include "calibration/evaluate/analytic.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

namespace cp = calbench::campaign;
namespace cal = calbench::calibration;
namespace fs = std::filesystem;

namespace {

// Answers `PROGRAM run TEST --json --out OUT --seed S ...` by TEST: ok writes a result with a
// summary and the arguments, reject exits 2 with a message, nokey writes a result without
// details.x, crash kills itself.
fs::path stand_in_program(const fs::path& dir) {
  const fs::path file = dir / "calbench-stand-in.sh";
  calbench::io::write_file_atomically(file, R"(#!/bin/sh
out="$5"
case "$2" in
  ok) printf '{"mean": 2.5, "sd": 0.5, "n": 3, "samples": [2, 2.5, 3], "details": {"x": 7}, "args": "%s"}\n' "$*" > "$out/result.json"; echo done ;;
  reject) echo "unknown key 'foo'" >&2; exit 2 ;;
  nokey) echo '{"mean": 1}' > "$out/result.json" ;;
  crash) kill -9 $$ ;;
esac
)");
  ::chmod(file.c_str(), 0755);
  return file;
}

cp::LabTestSettings settings(const fs::path& program, const std::string& test) {
  cp::LabTestSettings s;
  s.program = program;
  s.test = test;
  s.sets = {"samples=2"};
  s.quick = true;
  s.threads = 2;
  s.keys = {"material.particle_density", "material.plate_density"};
  s.responses = {{"Y", "mean"}, {"X", "details.x"}};
  return s;
}

// y = -29.5 + 0.1 A + 0.001 B: 7.5 to 13.5 over the small campaign's box, so its target 10 is met
// on a line.
cal::QuadraticResponse plane() {
  cal::QuadraticResponse f;
  f.constant = -29.5;
  f.linear = Eigen::Vector2d(0.1, 0.001);
  f.quadratic = Eigen::Matrix2d::Zero();
  return f;
}

cal::QuadraticEvaluator plane_evaluator() {
  return cal::QuadraticEvaluator(plane(), {"material.particle_density", "material.plate_density"}, "Y");
}

// Throws on its `fail_at`-th evaluation, as if the runner were killed mid-batch.
class DyingEvaluator : public cal::Evaluator {
 public:
  DyingEvaluator(cal::Evaluator& inner, int fail_at) : inner_(inner), fail_at_(fail_at) {}
  std::vector<std::string> parameters() const override { return inner_.parameters(); }
  std::vector<std::string> quantities() const override { return inner_.quantities(); }
  cal::Evaluation evaluate(const cal::Point& p) override {
    if (++calls_ == fail_at_) throw std::runtime_error("killed");
    return inner_.evaluate(p);
  }

 private:
  cal::Evaluator& inner_;
  int fail_at_, calls_ = 0;
};

class Counting : public cal::Evaluator {
 public:
  explicit Counting(cal::Evaluator& inner) : inner_(inner) {}
  std::vector<std::string> parameters() const override { return inner_.parameters(); }
  std::vector<std::string> quantities() const override { return inner_.quantities(); }
  cal::Evaluation evaluate(const cal::Point& p) override {
    ++calls;
    seen.push_back(p);
    return inner_.evaluate(p);
  }
  int calls = 0;
  std::vector<cal::Point> seen;

 private:
  cal::Evaluator& inner_;
};

cp::RunnerOptions quiet() {
  cp::RunnerOptions o;
  o.show_progress = false;
  return o;
}

}  // namespace

TEST_CASE("The lab-test evaluator's child gets the campaign runner's arguments", "[unit]") {
  cp::LabTestEvaluator e(settings("/bin/true", "density"));
  const auto args = e.arguments({{0.45, 7000.0}, 12, "/tmp/out"});
  CHECK(args == std::vector<std::string>{"run", "density", "--json", "--out", "/tmp/out", "--seed", "12", "--threads",
                                         "2", "--quick", "--set", "samples=2", "--set",
                                         "material.particle_density=0.45", "--set", "material.plate_density=7000"});
  const auto back = cp::settings_from_json(cp::settings_json(e.settings()));
  CHECK(cp::settings_json(back) == cp::settings_json(e.settings()));
  CHECK(e.parameters() == std::vector<std::string>{"material.particle_density", "material.plate_density"});
  CHECK(e.quantities() == std::vector<std::string>{"Y", "X"});
}

TEST_CASE("The lab-test evaluator reads a result, a rejected input, a missing key and a crash from its child", "[unit]") {
  calbench::test::TemporaryFolder tmp;
  const fs::path program = stand_in_program(tmp.path);

  cp::LabTestEvaluator ok(settings(program, "ok"));
  const auto e = ok.evaluate({{300.0, 7000.0}, 4, tmp.path / "ok"});
  REQUIRE(e.done());
  const auto* y = e.find("Y");
  REQUIRE(y);
  CHECK(y->mean == 2.5);
  CHECK(y->sd == 0.5);
  CHECK(y->n == 3);
  CHECK(y->samples == std::vector<double>{2, 2.5, 3});
  const auto* x = e.find("X");
  REQUIRE(x);
  CHECK(x->mean == 7.0);
  CHECK(x->n == 1);
  CHECK(e.artefacts == tmp.path / "ok");
  CHECK(nlohmann::json::parse(e.record)["args"].get<std::string>().find("--seed 4") != std::string::npos);
  CHECK(calbench::io::read_file(tmp.path / "ok" / "stdout.json") == "done\n");

  cp::LabTestEvaluator reject(settings(program, "reject"));
  const auto r = reject.evaluate({{300.0, 7000.0}, 1, tmp.path / "reject"});
  CHECK(r.status == cal::EvaluationStatus::rejected);
  CHECK(r.detail == "unknown key 'foo'");
  CHECK(r.error == "exit status 2: unknown key 'foo'");

  cp::LabTestEvaluator nokey(settings(program, "nokey"));
  const auto n = nokey.evaluate({{300.0, 7000.0}, 1, tmp.path / "nokey"});
  CHECK(n.status == cal::EvaluationStatus::failed);
  CHECK(n.error == "result.json has no number at 'details.x'");
  CHECK(n.record.find("\"mean\"") != std::string::npos);
  CHECK_FALSE(n.mean("Y"));

  cp::LabTestEvaluator crash(settings(program, "crash"));
  const auto c = crash.evaluate({{300.0, 7000.0}, 1, tmp.path / "crash"});
  CHECK(c.status == cal::EvaluationStatus::failed);
  CHECK(c.error == "killed by signal 9");

  CHECK_THROWS_AS(ok.evaluate({{300.0, 7000.0}, 1, {}}), std::invalid_argument);
  cp::LabTestEvaluator missing(settings(tmp.path / "no-such-program", "ok"));
  CHECK_THROWS_WITH(missing.evaluate({{300.0, 7000.0}, 1, tmp.path / "missing"}), Catch::Contains("cannot start"));
}

TEST_CASE("The lab-test evaluator's batch runs children side by side, each point in its own folder", "[unit]") {
  calbench::test::TemporaryFolder tmp;
  cp::LabTestEvaluator ok(settings(stand_in_program(tmp.path), "ok"));
  std::vector<cal::Point> points;
  for (int i = 0; i < 5; ++i) points.push_back({{300.0 + i, 7000.0}, std::uint64_t(10 + i), tmp.path / std::to_string(i)});
  std::vector<int> started, finished;
  cal::BatchHooks hooks;
  hooks.started = [&](std::size_t i) { started.push_back(int(i)); };
  hooks.finished = [&](std::size_t i, const cal::Evaluation& e) {
    CHECK(e.done());
    CHECK(e.artefacts == points[i].artefacts);
    const auto args = nlohmann::json::parse(e.record)["args"].get<std::string>();
    CHECK(args.find("--seed " + std::to_string(10 + i)) != std::string::npos);
    finished.push_back(int(i));
    return true;
  };
  ok.evaluate_batch(points, 2, hooks);
  CHECK(started == std::vector<int>{0, 1, 2, 3, 4});
  std::sort(finished.begin(), finished.end());
  CHECK(finished == std::vector<int>{0, 1, 2, 3, 4});
}

TEST_CASE("A campaign run through an analytic evaluator is stored, analysed and verified on the known level set",
          "[unit]") {
  calbench::test::TemporaryFolder tmp;
  calbench::test::SmallCampaign sc;
  sc.target = true;
  auto folder = cp::create_campaign_folder(calbench::test::write_small_campaign(tmp.path / "c.toml", sc).string(),
                                           tmp.path / "campaign");
  auto inner = plane_evaluator();
  Counting evaluator(inner);
  const auto run = [&](cp::CampaignFolder& f, const cp::RunnerOptions& o) {
    return cp::evaluate_pending(f, o, evaluator, 1);
  };
  const auto report = cp::calibrate(folder, quiet(), run);
  CHECK(report.design.done == 5);
  REQUIRE(report.verification);
  CHECK(report.verification->done == 2);
  CHECK(evaluator.calls == 7);
  // Each run's point is its row's actual values and seed, its artefacts in its run folder.
  for (const auto& row : folder.db.runs()) {
    CHECK(row.status == "done");
    CHECK(row.artefacts == cp::run_folder(row.run_id).string());
    REQUIRE(row.response);
    CHECK(*row.response == Approx(plane().value(Eigen::Vector2d(row.actual[0], row.actual[1]))));
  }
  CHECK(evaluator.seen.front().artefacts == fs::absolute(folder.dir) / cp::run_folder(1));
  CHECK(evaluator.seen.front().seed == 1);
  // The linear model is exact, so the optimum is on the plane's level set 10 and so is every verification run.
  const auto analysis = nlohmann::json::parse(report.analysis_json);
  const auto opt = analysis["optimum"]["factors"];
  CHECK(plane().value(Eigen::Vector2d(opt["A"].get<double>(), opt["B"].get<double>())) == Approx(10.0).margin(1e-6));
  for (const auto& row : folder.db.runs("verification")) CHECK(*row.response == Approx(10.0).margin(1e-6));
}

TEST_CASE("A campaign runner stopped mid-batch resumes with the runs left running and pending, and no done run again",
          "[unit]") {
  calbench::test::TemporaryFolder tmp;
  auto folder = cp::create_campaign_folder(calbench::test::write_small_campaign(tmp.path / "c.toml").string(),
                                           tmp.path / "campaign");
  auto inner = plane_evaluator();
  DyingEvaluator dying(inner, 3);
  CHECK_THROWS_WITH(cp::evaluate_pending(folder, quiet(), dying, 1), "killed");
  auto counts = folder.db.counts();
  CHECK(counts.done == 2);
  CHECK(counts.running == 1);
  CHECK(counts.pending == 2);

  auto reopened = cp::open_campaign_folder(folder.dir);
  Counting counting(inner);
  const auto report = cp::evaluate_pending(reopened, quiet(), counting, 2);
  CHECK(report.reset_running == 1);
  CHECK(report.launched == 3);
  CHECK(counting.calls == 3);
  CHECK(report.counts.done == 5);
  for (const auto& row : reopened.db.runs()) CHECK(row.attempts == (row.run_id == 3 ? 2 : 1));
}

TEST_CASE("A campaign whose first evaluation rejects its input stops before starting another", "[unit]") {
  calbench::test::TemporaryFolder tmp;
  auto folder = cp::create_campaign_folder(calbench::test::write_small_campaign(tmp.path / "c.toml").string(),
                                           tmp.path / "campaign");
  cp::LabTestEvaluator reject(settings(stand_in_program(tmp.path), "reject"));
  CHECK_THROWS_WITH(cp::evaluate_pending(folder, quiet(), reject, 1),
                    Catch::Contains("rejected its input, so every run would: unknown key 'foo'"));
  const auto counts = folder.db.counts();
  CHECK(counts.failed == 1);
  CHECK(counts.pending == 4);
}
