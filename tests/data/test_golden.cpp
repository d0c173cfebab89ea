// The regression pins kept in files (tests/support/golden.hpp): compared as stored, rewritten in
// place by the regenerate switch, and a missing pin an error rather than a pass.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "tests/support/golden.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench::test;

namespace {

std::string contents(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("A pinned value is read back to compare with, and rewritten in place only when regenerating", "[unit]") {
  TemporaryFolder dir;
  const auto file = dir.path / "pins.txt";
  {
    std::ofstream out(file);
    out << "# where the numbers came from\nratio = 0.4239\nname = 0x075ecc11070bd9ba\n";
  }
  // Comparing: the stored value, whatever was computed.
  CHECK(golden_number(file, "ratio", 0.5, false) == 0.4239);
  CHECK(golden(file, "name", "0x0000000000000000", false) == "0x075ecc11070bd9ba");
  CHECK(contents(file) == "# where the numbers came from\nratio = 0.4239\nname = 0x075ecc11070bd9ba\n");
  // A pin that is not there fails, naming the key, the file and the switch.
  CHECK_THROWS_WITH(golden(file, "missing", "1", false),
                    Catch::Contains("'missing'") && Catch::Contains("pins.txt") && Catch::Contains("CALBENCH_REGENERATE=1"));
  // Regenerating: the computed value replaces the stored one; the comment and the other keys stay.
  CHECK(golden_number(file, "ratio", 0.1 + 0.2, true) == 0.1 + 0.2);
  CHECK(contents(file) ==
        "# where the numbers came from\nratio = 0.30000000000000004\nname = 0x075ecc11070bd9ba\n");
  CHECK(golden_number(file, "ratio", 1.0, false) == 0.1 + 0.2);  // read back as the same double
  CHECK(golden(file, "missing", "1", true) == "1");
  CHECK(golden_value(file, "missing") == std::optional<std::string>("1"));
  // A pin that is not a number, or not only one, is reported as such.
  CHECK(golden(file, "word", "0.5 and more", true) == "0.5 and more");
  CHECK_THROWS_WITH(golden_number(file, "word", 1.0, false), Catch::Contains("'word'") && Catch::Contains("not a number"));
  CHECK(golden(file, "word", "none", true) == "none");
  CHECK_THROWS_WITH(golden_number(file, "word", 1.0, false), Catch::Contains("not a number"));
}

TEST_CASE("The regenerate switch is CALBENCH_REGENERATE=1 and nothing else", "[unit]") {
  const char* before = std::getenv("CALBENCH_REGENERATE");
  const std::optional<std::string> saved = before ? std::optional<std::string>(before) : std::nullopt;
  ::unsetenv("CALBENCH_REGENERATE");
  CHECK_FALSE(regenerating());
  ::setenv("CALBENCH_REGENERATE", "0", 1);
  CHECK_FALSE(regenerating());
  ::setenv("CALBENCH_REGENERATE", "1", 1);
  CHECK(regenerating());
  if (saved)
    ::setenv("CALBENCH_REGENERATE", saved->c_str(), 1);
  else
    ::unsetenv("CALBENCH_REGENERATE");
}
