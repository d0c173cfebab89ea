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

TEST_CASE("A user file and --set values layer over a default config, and errors name where a value came from", "[unit]") {
  auto doc = calbench::config::Document::parse("repeats = 20\n[contact]\nrestitution = 0.56\nfriction = 0.62\n"
                                                "[quick]\nrepeats = 3\n",
                                                "default.toml");
  auto user = calbench::config::Document::parse("\n\n[contact]\nrestitution = 'high'\n", "user.toml");
  doc.overlay(user);
  doc.take_section("quick", true);
  doc.set("contact.friction=0.5");
  doc.set("label=bare words");
  const auto root = doc.root();
  CHECK(root.integer("repeats") == 3);
  CHECK(root.table("contact").number("friction") == 0.5);
  CHECK(root.string("label") == "bare words");
  CHECK_FALSE(root.contains("quick"));
  try {
    root.table("contact").number("restitution");
    FAIL("a string where a number belongs must be an error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("user.toml:4") && Catch::Contains("contact.restitution"));
  }
  CHECK_THROWS_WITH(doc.set("repeats.count=2"), Catch::Contains("'repeats' is a value, not a table"));
  CHECK_THROWS_WITH(doc.set("no_equals_sign"), Catch::Contains("expected key=value"));
  doc.set("typo_key=1");
  root.table("contact");
  CHECK_THROWS_WITH(root.finish(), Catch::Contains("typo_key"));
}

TEST_CASE("Without --quick a config's quick section changes nothing", "[unit]") {
  auto doc = calbench::config::Document::parse("repeats = 20\n[quick]\nrepeats = 3\n", "default.toml");
  doc.take_section("quick", false);
  CHECK(doc.root().integer("repeats") == 20);
  CHECK_FALSE(doc.root().contains("quick"));
}
