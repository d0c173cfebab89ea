// How analyze() chooses factor columns and their coding, and every way it refuses bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "calibration/rsm/analysis.hpp"

using namespace calbench::calibration;

namespace {
const std::string table3 = std::string(CALBENCH_SOURCE_DIR) + "/data/cotton_stalk/table3_ccd.csv";

AnalysisOptions response(const std::string& name) {
  AnalysisOptions o;
  o.response = name;
  return o;
}

// Table 3 rewritten as a design file: actual units, coding in `# factor` lines, a text point_type.
std::string table3_as_design_file() {
  const DataTable t = DataTable::read(table3);
  const auto factors = parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20");
  std::ostringstream out;
  out.precision(17);
  for (const auto& f : factors) out << "# factor " << f.name << " low=" << f.low << " high=" << f.high << " unit=-\n";
  out << "std_order,run_order,point_type,X1,X2,X3,Y\n";
  const double alpha = std::pow(8.0, 0.25);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    out << r + 1 << ',' << t.rows() - r << ",some_type";
    for (std::size_t f = 0; f < 3; ++f) {
      double coded = t.numeric_column(factors[f].name)(static_cast<Eigen::Index>(r));
      if (std::abs(std::abs(coded) - 1.68) < 1e-9) coded = std::copysign(alpha, coded);
      out << ',' << factors[f].to_actual(coded);
    }
    out << ',' << t.cell(r, t.column_index("Y")) << '\n';
  }
  return out.str();
}
}  // namespace

TEST_CASE("by default the factors are all columns but the response, meta columns and the response's statistics",
          "[unit]") {
  const Analysis a = analyze(DataTable::read(table3), response("Y"));
  REQUIRE(a.factors.size() == 3);  // run and Y_sd are not factors
  CHECK(a.factors[0].name == "X1");
  CHECK(a.factors[2].name == "X3");
  CHECK(a.input_was_coded);
  CHECK(a.actual_model.coefficients.isApprox(a.coded_model.coefficients));  // no ranges: coded = actual
}

TEST_CASE("a design file in actual units with '# factor' lines needs no ranges and gives the coded analysis",
          "[statistics]") {
  const DataTable design = DataTable::parse(table3_as_design_file(), "design.csv");
  const Analysis from_file = analyze(design, response("Y"));
  CHECK_FALSE(from_file.input_was_coded);
  REQUIRE(from_file.factors.size() == 3);
  CHECK(from_file.factors[1].low == 0.45);

  AnalysisOptions o = response("Y");
  o.ranges = parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20");
  o.snap_alpha = std::pow(8.0, 0.25);
  const Analysis from_coded = analyze(DataTable::read(table3), o);
  REQUIRE(from_file.anova.size() == from_coded.anova.size());
  for (std::size_t r = 0; r < from_file.anova.size(); ++r)
    CHECK(from_file.anova[r].ss == Approx(from_coded.anova[r].ss).epsilon(1e-9));
  CHECK(from_file.actual_model.coefficients.isApprox(from_coded.actual_model.coefficients, 1e-9));

  // The same file with the ranges given on the command line instead and --actual.
  o.coded_input = false;
  o.snap_alpha.reset();
  const Analysis from_ranges = analyze(design, o);
  CHECK(from_ranges.fit.r2 == Approx(from_file.fit.r2).epsilon(1e-12));
  // Ranges for coded columns contradict the file's '# factor' lines.
  o.coded_input = true;
  CHECK_THROWS_WITH(analyze(design, o), Catch::Contains("design.csv") && Catch::Contains("in actual units"));
}

TEST_CASE("a coded file with '# coding' lines gives the actual-units equation without ranges", "[statistics]") {
  std::ifstream in(table3);
  std::ostringstream text;
  text << "# coding X1 low=0.16 high=0.48\n# coding X2 low=0.45 high=0.65\n# coding X3 low=0.10 high=0.20\n"
       << in.rdbuf();
  AnalysisOptions o = response("Y");
  o.snap_alpha = std::pow(8.0, 0.25);
  const Analysis a = analyze(DataTable::parse(text.str(), "coded.csv"), o);
  CHECK(a.input_was_coded);
  CHECK(a.factors[2].high == 0.20);
  CHECK(a.actual_model.coefficients(0) == Approx(57.52).margin(0.005));  // eq. (10)
  const std::string mixed = "# coding X1 low=0 high=1\n# factor X2 low=0 high=1\nX1,X2,Y\n0,0,1\n1,1,2\n";
  CHECK_THROWS_WITH(coding_from_comments(DataTable::parse(mixed, "mixed.csv")),
                    Catch::Contains("mixed.csv:2") && Catch::Contains("either actual"));
}

TEST_CASE("snapping replaces printed axial levels and nothing else", "[unit]") {
  AnalysisOptions o = response("Y");
  o.snap_alpha = 1.68179;
  const Analysis a = analyze(DataTable::read(table3), o);
  CHECK(a.snapped_values == 6);
  CHECK(a.coded_settings(8, 0) == -1.68179);
  CHECK(a.coded_settings(9, 0) == 1.68179);
  CHECK(a.coded_settings(0, 0) == -1.0);
}

TEST_CASE("analyze refuses bad input naming the file and the column, key or value", "[unit]") {
  const DataTable t = DataTable::read(table3);
  SECTION("no response, or a response that does not exist") {
    CHECK_THROWS_WITH(analyze(t, response("")), Catch::Contains("table3_ccd.csv") && Catch::Contains("no response"));
    CHECK_THROWS_WITH(analyze(t, response("angle")),
                      Catch::Contains("table3_ccd.csv") && Catch::Contains("no column 'angle'"));
  }
  SECTION("a non-numeric cell in the response or a factor") {
    const DataTable bad = DataTable::parse("A,B,Y\n-1,-1,1\n1,-1,2\n-1,1,x3\n1,1,4\n0,0,2\n", "bad.csv");
    CHECK_THROWS_WITH(analyze(bad, response("Y")), Catch::Contains("bad.csv:4") && Catch::Contains("column 'Y'") &&
                                                       Catch::Contains("'x3'"));
    const DataTable bad_factor = DataTable::parse("A,B,Y\n-1,-1,1\n1,-1,2\n-1,?,3\n1,1,4\n0,0,2\n", "bf.csv");
    CHECK_THROWS_WITH(analyze(bad_factor, response("Y")), Catch::Contains("bf.csv:4") && Catch::Contains("column 'B'"));
  }
  SECTION("factor columns that do not exist, repeat, or include the response") {
    AnalysisOptions o = response("Y");
    o.factor_columns = {"X1", "X4"};
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("no column 'X4'"));
    o.factor_columns = {"X1", "X1"};
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("'X1' is given twice"));
    o.factor_columns = {"X1", "Y"};
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("'Y' is the response"));
  }
  SECTION("ranges that miss a factor or name a column that is not a factor") {
    AnalysisOptions o = response("Y");
    o.ranges = parse_factors("X1=0.16:0.48,X2=0.45:0.65");
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("factor column 'X3' has no range"));
    o.ranges = parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.1:0.2,X9=0:1");
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("'X9'") && Catch::Contains("not a factor column"));
  }
  SECTION("columns said to be actual without any coding") {
    AnalysisOptions o = response("Y");
    o.coded_input = false;
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("actual units but no ranges"));
  }
  SECTION("too few runs for the model") {
    AnalysisOptions o = response("Y");
    o.order = ModelOrder::cubic;  // 20 terms for 20 runs
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("table3_ccd.csv"));
    const DataTable tiny = DataTable::parse("A,B,Y\n-1,-1,1\n1,-1,2\n-1,1,3\n", "tiny.csv");
    CHECK_THROWS_WITH(analyze(tiny, response("Y")),
                      Catch::Contains("tiny.csv") && Catch::Contains("too few runs") && Catch::Contains("3 runs"));
    AnalysisOptions linear = response("Y");
    linear.order = ModelOrder::linear;  // 3 runs, 3 terms: an exact fit without residual
    CHECK_THROWS_WITH(analyze(tiny, linear), Catch::Contains("no residual degrees of freedom"));
  }
  SECTION("aliased terms") {
    const DataTable square = DataTable::parse("A,B,Y\n-1,-1,1\n1,-1,2\n-1,1,3\n1,1,5\n-1,-1,1.2\n1,1,5.1\n", "sq.csv");
    CHECK_THROWS_WITH(analyze(square, response("Y")),
                      Catch::Contains("sq.csv") && Catch::Contains("aliased term(s) A^2, B^2"));
  }
  SECTION("a bad term list or model options") {
    AnalysisOptions o = response("Y");
    o.terms = "X1,X7";
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("X7"));
    o = response("Y");
    o.alpha_out = 1.5;
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("alpha_out") && Catch::Contains("1.5"));
    o = response("Y");
    o.snap_alpha = -1;
    CHECK_THROWS_WITH(analyze(t, o), Catch::Contains("snap alpha"));
  }
  SECTION("a constant response") {
    const DataTable flat = DataTable::parse("A,Y\n-1,3\n0,3\n1,3\n0,3\n", "flat.csv");
    AnalysisOptions o = response("Y");
    o.order = ModelOrder::linear;
    CHECK_THROWS_WITH(analyze(flat, o), Catch::Contains("flat.csv") && Catch::Contains("constant"));
  }
  SECTION("malformed '# factor' lines") {
    CHECK_THROWS_WITH(analyze(DataTable::parse("# factor A low=0 high=x\nA,Y\n1,2\n2,3\n3,5\n", "f.csv"), response("Y")),
                      Catch::Contains("f.csv:1") && Catch::Contains("high='x'"));
    CHECK_THROWS_WITH(analyze(DataTable::parse("# factor A low=0\nA,Y\n1,2\n2,3\n3,5\n", "f.csv"), response("Y")),
                      Catch::Contains("f.csv:1") && Catch::Contains("missing high="));
    CHECK_THROWS_WITH(analyze(DataTable::parse("# factor A low=2 high=1\nA,Y\n1,2\n2,3\n3,5\n", "f.csv"), response("Y")),
                      Catch::Contains("must be greater"));
    CHECK_THROWS_WITH(analyze(DataTable::parse("# factor B low=0 high=1\nA,Y\n1,2\n2,3\n3,5\n", "f.csv"), response("Y")),
                      Catch::Contains("no column 'B'"));
  }
}
