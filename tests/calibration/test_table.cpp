#include <catch2/catch.hpp>

#include <string>

#include "calibration/table/data_table.hpp"

using namespace calbench::calibration;

TEST_CASE("a CSV with comments, quoted header fields and blank lines reads into named numeric columns", "[unit]") {
  const DataTable t = DataTable::parse("# a comment\n\"Obs\",\"y\", \"x, with comma\"\n1,2.5,-3e2\n\n# mid\n2, +4 ,1\n",
                                       "mem.csv");
  REQUIRE(t.columns() == std::vector<std::string>{"Obs", "y", "x, with comma"});
  REQUIRE(t.rows() == 2);
  CHECK(t.line(0) == 3);
  CHECK(t.line(1) == 6);
  CHECK(t.comments() == std::vector<std::string>{" a comment", " mid"});
  CHECK(t.comment_lines() == std::vector<int>{1, 5});
  const Eigen::VectorXd x = t.numeric_column("x, with comma");
  CHECK(x(0) == -300.0);
  CHECK(x(1) == 1.0);
  CHECK(t.numeric_column("y")(1) == 4.0);
}

TEST_CASE("CRLF line ends and a missing final newline are accepted", "[unit]") {
  const DataTable t = DataTable::parse("a,b\r\n1,2\r\n3,4", "crlf.csv");
  REQUIRE(t.rows() == 2);
  CHECK(t.numeric_column("b")(1) == 4.0);
}

TEST_CASE("a UTF-8 byte-order mark before the header is not part of the first column name", "[unit]") {
  const DataTable t = DataTable::parse("\xEF\xBB\xBFrun,y\n1,2\n", "bom.csv");
  CHECK(t.columns().front() == "run");
}

TEST_CASE("a doubled quote inside a quoted field is a literal quote", "[unit]") {
  const DataTable t = DataTable::parse("name,v\n\"say \"\"hi\"\"\",1\n", "q.csv");
  CHECK(t.cell(0, 0) == "say \"hi\"");
}

TEST_CASE("a text column is fine until it is used as a number", "[unit]") {
  const DataTable t = DataTable::parse("point_type,x\naxial,1\ncenter,0\n", "d.csv");
  CHECK_FALSE(t.is_numeric(0));
  CHECK(t.is_numeric(1));
  CHECK_THROWS_WITH(t.numeric_column("point_type"),
                    Catch::Contains("d.csv:2") && Catch::Contains("'point_type'") && Catch::Contains("'axial'") &&
                        Catch::Contains("expected a finite number"));
}

TEST_CASE("the Longley reference file reads with its quoted header", "[unit]") {
  const DataTable t = DataTable::read(std::string(CALBENCH_SOURCE_DIR) + "/tests/reference/longley.csv");
  CHECK(t.columns().front() == "Obs");
  CHECK(t.rows() == 16);
  CHECK(t.numeric_column("YEAR")(15) == 1962.0);
}

TEST_CASE("bad CSV input is refused with the file, the line and the column", "[unit]") {
  SECTION("an empty file") {
    CHECK_THROWS_WITH(DataTable::parse("", "e.csv"), Catch::Contains("e.csv") && Catch::Contains("empty file"));
    CHECK_THROWS_WITH(DataTable::parse("# only comments\n\n", "e.csv"), Catch::Contains("empty file"));
  }
  SECTION("a header without data rows") {
    CHECK_THROWS_WITH(DataTable::parse("a,b\n", "h.csv"), Catch::Contains("h.csv") && Catch::Contains("no data rows"));
  }
  SECTION("a ragged row") {
    CHECK_THROWS_WITH(DataTable::parse("a,b\n1,2\n3\n", "r.csv"),
                      Catch::Contains("r.csv:3") && Catch::Contains("1 fields, expected 2"));
    CHECK_THROWS_WITH(DataTable::parse("a,b\n1,2,3\n", "r.csv"), Catch::Contains("r.csv:2") && Catch::Contains("3 fields"));
  }
  SECTION("a non-numeric cell") {
    const DataTable t = DataTable::parse("a,b\n1,2\n3,4.5.6\n", "n.csv");
    CHECK_THROWS_WITH(t.numeric_column("b"), Catch::Contains("n.csv:3") && Catch::Contains("column 'b'") &&
                                                 Catch::Contains("'4.5.6' is not a number"));
  }
  SECTION("an empty cell, and a non-finite one") {
    const DataTable t = DataTable::parse("a,b\n1,\nnan,2\n", "m.csv");
    CHECK_THROWS_WITH(t.numeric_column("b"), Catch::Contains("m.csv:2") && Catch::Contains("empty cell"));
    CHECK_THROWS_WITH(t.numeric_column("a"), Catch::Contains("m.csv:3") && Catch::Contains("'nan'"));
  }
  SECTION("a missing column") {
    const DataTable t = DataTable::parse("a,b\n1,2\n", "c.csv");
    CHECK_THROWS_WITH(t.numeric_column("Y"),
                      Catch::Contains("c.csv") && Catch::Contains("no column 'Y'") && Catch::Contains("a, b"));
  }
  SECTION("an unnamed or repeated header column") {
    CHECK_THROWS_WITH(DataTable::parse("a,,c\n1,2,3\n", "u.csv"),
                      Catch::Contains("u.csv:1") && Catch::Contains("column 2") && Catch::Contains("no name"));
    CHECK_THROWS_WITH(DataTable::parse("a,b,a\n1,2,3\n", "u.csv"), Catch::Contains("'a' appears twice"));
  }
  SECTION("an unterminated quote") {
    CHECK_THROWS_WITH(DataTable::parse("a,b\n\"1,2\n", "q.csv"),
                      Catch::Contains("q.csv:2") && Catch::Contains("unterminated"));
  }
  SECTION("a file that does not exist") {
    CHECK_THROWS_WITH(DataTable::read("/nonexistent/x.csv"), Catch::Contains("/nonexistent/x.csv"));
  }
}
