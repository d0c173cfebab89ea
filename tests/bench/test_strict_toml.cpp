#include <catch2/catch.hpp>

#include "bench/config/strict_toml.hpp"

using calbench::config::Document;

TEST_CASE("an unknown key is an error with its file line and a did-you-mean hint", "[unit]") {
  const auto doc = Document::parse("[contact]\nrestitution = 0.5\nstatic_fricton = 0.4\n", "case.toml");
  const auto c = doc.root().table("contact");
  CHECK(c.number("restitution") == 0.5);
  CHECK(c.number("static_friction", 0.3) == 0.3);
  CHECK_THROWS_WITH(doc.root().finish_all(),
                    Catch::Contains("case.toml:3") && Catch::Contains("contact.static_fricton") &&
                        Catch::Contains("did you mean 'static_friction'"));
}

TEST_CASE("a value of the wrong type or out of range names the key, the range and the line", "[unit]") {
  const auto doc = Document::parse("a = \"x\"\nb = 2.5\n", "f.toml");
  const auto r = doc.root();
  CHECK_THROWS_WITH(r.number("a"), Catch::Contains("f.toml:1") && Catch::Contains("'a'") &&
                                       Catch::Contains("expected a number") && Catch::Contains("string"));
  CHECK_THROWS_WITH(r.number_in("b", 0, 1), Catch::Contains("f.toml:2") && Catch::Contains("[0, 1]"));
  CHECK_THROWS_WITH(r.number("c"), Catch::Contains("missing"));
}

TEST_CASE("invalid TOML is reported with the file and line", "[unit]") {
  CHECK_THROWS_WITH(Document::parse("a = 1\nb = = 2\n", "bad.toml"),
                    Catch::Contains("bad.toml:2") && Catch::Contains("not valid TOML"));
}

TEST_CASE("a choice outside its list is rejected with the list and a hint", "[unit]") {
  const auto doc = Document::parse("normal = \"herts\"\n", "m.toml");
  CHECK_THROWS_WITH(doc.root().choice("normal", {"hertz", "none"}, "hertz"),
                    Catch::Contains("hertz, none") && Catch::Contains("did you mean 'hertz'"));
}
