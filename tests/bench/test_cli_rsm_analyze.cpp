// `calbench rsm analyze` as a user runs it: the program itself, its JSON and its errors.
#include <catch2/catch.hpp>

#include "tests/support/run_command.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using Run = calbench::test::CommandResult;  // `out` holds stdout and stderr together

Run run(const std::string& arguments) { return calbench::test::run_calbench(arguments, {{}, true}); }

const std::string table3 = std::string(CALBENCH_SOURCE_DIR) + "/data/cotton_stalk/table3_ccd.csv";
const std::string paper_options = " --response Y --coded --ranges X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20 --alpha-snap 1.68179";

double rounded(double v, int decimals) { return std::round(v * std::pow(10.0, decimals)) / std::pow(10.0, decimals); }

}  // namespace

TEST_CASE("rsm analyze --json on Table 3 writes the documented keys and the paper's numbers", "[cli]") {
  const Run r = run("rsm analyze " + table3 + paper_options + " --json --curves 11");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"anova", "fit", "coefficients", "diagnostics", "canonical", "factors", "eliminated"})
    CHECK(j.contains(key));

  const auto& anova = j.at("anova");
  REQUIRE(anova.size() == 14);
  CHECK(anova[0].at("source") == "Model");
  CHECK(rounded(anova[0].at("f").get<double>(), 2) == 29.88);
  for (const char* key : {"source", "ss", "df", "ms", "f", "p"}) CHECK(anova[0].contains(key));
  CHECK(anova[11].at("source") == "Lack of Fit");
  CHECK(rounded(anova[11].at("p").get<double>(), 4) == 0.4959);
  CHECK(anova[13].at("source") == "Cor Total");
  CHECK(anova[13].at("ms").is_null());
  CHECK(anova[10].at("f").is_null());  // Residual

  const auto& fit = j.at("fit");
  for (const char* key : {"r2", "r2_adj", "r2_pred", "cv_percent", "adeq_precision", "std_dev", "mean", "press"})
    CHECK(fit.contains(key));
  CHECK(rounded(fit.at("r2").get<double>(), 4) == 0.9641);
  CHECK(rounded(fit.at("adeq_precision").get<double>(), 2) == 22.04);

  const auto& coefficients = j.at("coefficients");
  CHECK(rounded(coefficients.at("actual").at("X1").get<double>(), 2) == -71.21);
  CHECK(rounded(coefficients.at("actual").at("X3^2").get<double>(), 2) == 311.63);
  CHECK(coefficients.at("coded").size() == 10);
  CHECK(coefficients.at("detail").size() == 10);
  CHECK(coefficients.at("detail")[0].at("vif").is_null());  // the intercept

  CHECK(j.at("diagnostics").at("runs").size() == 20);
  CHECK(j.at("diagnostics").at("runs")[0].at("line") == 8);  // first data row of table3_ccd.csv
  CHECK(j.at("diagnostics").at("normal_plot").size() == 20);
  CHECK(j.at("canonical").at("available") == true);
  CHECK(j.at("curves").size() == 3);
  CHECK(j.at("curves")[0].at("response").size() == 11);
  CHECK(j.at("grids").size() == 3);
}

TEST_CASE("rsm analyze prints a Design-Expert style report by default", "[cli]") {
  const Run r = run("rsm analyze " + table3 + paper_options + " --reduce");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("Lack of Fit") && Catch::Contains("Pure Error") && Catch::Contains("Cor Total") &&
                        Catch::Contains("Adeq Precision") && Catch::Contains("Final equation in actual factors"));
  CHECK_THAT(r.out, Catch::Contains("Eliminated (backward, p > alpha out): X2X3"));
}

TEST_CASE("rsm analyze of a bad file exits non-zero naming the file, row and column", "[cli]") {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("test_cli_rsm_analyze_bad_" + std::to_string(::getpid()) + ".csv"))
          .string();
  {
    std::ofstream out(path);
    out << "# a comment\nX1,X2,Y\n-1,-1,1\n1,-1,2\n-1,1,abc\n1,1,4\n0,0,2.5\n";
  }
  const Run bad_cell = run("rsm analyze " + path + " --response Y --model linear");
  CHECK(bad_cell.status == 2);
  CHECK_THAT(bad_cell.out, Catch::Contains(path + ":5") && Catch::Contains("column 'Y'") &&
                               Catch::Contains("'abc'"));
  const Run missing = run("rsm analyze " + path + " --response Z");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.out, Catch::Contains("no column 'Z'"));
  const Run no_file = run("rsm analyze /nonexistent/runs.csv --response Y");
  CHECK(no_file.status == 2);
  CHECK_THAT(no_file.out, Catch::Contains("/nonexistent/runs.csv"));
  std::remove(path.c_str());
}
