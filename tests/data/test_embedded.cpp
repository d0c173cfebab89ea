#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "data/embedded.hpp"

using namespace calbench::data;

TEST_CASE("every file of data/cotton_stalk is embedded byte for byte", "[unit]") {
  const auto paths = embedded_paths("cotton_stalk/");
  REQUIRE(paths.size() >= 5);
  for (const auto& p : paths) {
    std::ifstream in(std::string(CALBENCH_SOURCE_DIR) + "/data/" + p, std::ios::binary);
    REQUIRE(in);
    std::ostringstream ss;
    ss << in.rdbuf();
    CHECK(ss.str() == std::string(require_embedded_file(p)));
  }
}

TEST_CASE("asking for a file that is not embedded names it", "[unit]") {
  CHECK_FALSE(embedded_file("nope.csv"));
  CHECK_THROWS_WITH(require_embedded_file("nope.csv"), Catch::Contains("nope.csv"));
}
