// Stalk-particle templates from TOML (bench/particle/stalk_template.hpp): the embedded cotton
// stalk, strictness, and another crop's stalk added without code.
#include <catch2/catch.hpp>

#include "bench/paper/paper_data.hpp"
#include "bench/particle/stalk_template.hpp"

using namespace calbench;

TEST_CASE("The embedded cotton-stalk template carries the paper's geometry, radii, size law and density",
          "[unit]") {
  const auto t = particle::load_stalk_template(particle::default_stalk_template);
  CHECK(t.name == "cotton_stalk");
  CHECK(t.length == Approx(20e-3));
  CHECK(t.diameter == Approx(10e-3));
  CHECK(t.density == paper::load_paper_data().table1.stalk_density);  // Table 1, one source of truth checked
  CHECK(t.size_law.min_factor == 0.5);
  CHECK(t.size_law.max_factor == 1.0);
  CHECK_FALSE(t.size_law.independent);
  const auto& p = t.level("paper");
  CHECK(p.kind == "shell_and_core");
  CHECK(p.shell_and_core.epidermis_radius == Approx(1e-3));
  CHECK(p.shell_and_core.inner_radius == Approx(2e-3));
  CHECK(t.level("coarse").layered_rings.ring_spheres == 0);
  CHECK(t.level("medium").layered_rings.ring_spheres == 6);
  CHECK_THAT(t.provenance, Catch::Contains("612") && Catch::Contains("494 + 108 = 602"));
}

TEST_CASE("The template's paper level gives the counts the dem tests pin", "[unit]") {
  const auto t = particle::load_stalk_template(particle::default_stalk_template);
  const auto p = dem::particle::build_stalk(t, t.level("paper"));
  CHECK(p.count(dem::particle::Tissue::epidermis) == 488);
  CHECK(p.count(dem::particle::Tissue::inner) == 108);
}

TEST_CASE("An unknown key in a template is an error naming the line with a did-you-mean hint", "[unit]") {
  const std::string text =
      "name = \"x\"\nlength_mm = 20\ndiameter_mm = 10\ndensity = 300\n"
      "[[level]]\nname = \"coarse\"\nkind = \"layered_rings\"\nlayers = 4\nring_sphere = 0\n";
  CHECK_THROWS_WITH(particle::parse_stalk_template(text, "x.toml"),
                    Catch::Contains("x.toml:9") && Catch::Contains("ring_sphere") &&
                        Catch::Contains("did you mean 'ring_spheres'"));
}

TEST_CASE("Out-of-range template values name the key, the range and the line", "[unit]") {
  const std::string text =
      "name = \"x\"\nlength_mm = 20\ndiameter_mm = 10\ndensity = 300\n[size]\nmin_factor = 0.9\nmax_factor = 0.5\n"
      "[[level]]\nname = \"coarse\"\nkind = \"layered_rings\"\nlayers = 4\n";
  CHECK_THROWS_WITH(particle::parse_stalk_template(text, "y.toml"),
                    Catch::Contains("y.toml:7") && Catch::Contains("size.max_factor") && Catch::Contains("0.9"));
  CHECK_THROWS_WITH(particle::parse_stalk_template("name = \"x\"\nlength_mm = 20\ndiameter_mm = 10\ndensity = 300\n"
                                                   "[[level]]\nname = \"c\"\nkind = \"layered_rings\"\nlayers = 0\n",
                                                   "z.toml"),
                    Catch::Contains("z.toml:8") && Catch::Contains("layers") && Catch::Contains("got 0"));
}

TEST_CASE("Another crop's stalk is a new template file, with no code", "[unit]") {
  // A thinner, longer stalk (say, maize or sunflower fragments): only the numbers differ.
  const std::string text = R"(name = "other_stalk"
length_mm = 24.0
diameter_mm = 6.0
density = 250.0
[size]
min_factor = 0.8
max_factor = 1.2
independent = true
[[level]]
name = "fine"
epidermis_radius_mm = 0.75
epidermis_spacing_mm = 1.0
inner_radius_mm = 1.5
inner_grid_spacing_mm = 1.5
inner_layer_spacing_mm = 1.5
[[level]]
name = "chain"
kind = "layered_rings"
layers = 6
)";
  const auto t = particle::parse_stalk_template(text, "other.toml");
  CHECK(t.size_law.independent);
  const auto chain = dem::particle::build_stalk(t, t.level("chain"));
  CHECK(chain.shape.radii.size() == 6);
  CHECK(chain.mass.mass == Approx(250.0 * M_PI * 9e-6 * 24e-3).epsilon(1e-3));
  const auto fine = dem::particle::build_stalk(t, t.level("fine"));
  CHECK(dem::particle::epidermis_gap(fine) < 0.0);
  CHECK(fine.count(dem::particle::Tissue::inner) > 0);
}
