// The cotton-stalk clump (dem/particle/stalk.hpp): the paper's shell-and-core model, the coarser
// levels' volume match and what they give up in inertia and outline, the size law, and a stalk
// dropped on a plane coming to rest on its side.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <random>

#include "dem/particle/stalk.hpp"
#include "tests/dem/helpers.hpp"
#include "tests/dem/stalk_recipe.hpp"

using namespace calbench::dem;
using namespace calbench::dem::particle;

namespace {

const StalkParticle& built(const std::string& level) {
  static const auto t = test::cotton_stalk();
  static const StalkParticle paper = build_stalk(t, t.level("paper"));
  static const StalkParticle medium = build_stalk(t, t.level("medium"));
  static const StalkParticle coarse = build_stalk(t, t.level("coarse"));
  return level == "paper" ? paper : level == "medium" ? medium : coarse;
}

}  // namespace

TEST_CASE("The paper level has the printed 108 inner spheres and an epidermis count near the printed 494",
          "[unit]") {
  const auto& p = built("paper");
  // The documented rule: rings of ceil(2 pi 4 / 1.1) = 23 at ceil(18 / 1.1) + 1 = 18 heights, and
  // per end disc rings of radius 0, 1, 2, 3 mm with 1, 6, 12, 18 spheres; inner 3 x 3 x 12.
  CHECK(p.count(Tissue::epidermis) == 23 * 18 + 2 * (1 + 6 + 12 + 18));
  CHECK(p.count(Tissue::inner) == 108);
  CHECK(std::abs(static_cast<double>(p.count(Tissue::epidermis)) - 494.0) / 494.0 < 0.02);
  for (std::size_t i = 0; i < p.tissue.size(); ++i)
    CHECK(p.shape.radii[i] == (p.tissue[i] == Tissue::epidermis ? 1e-3 : 2e-3));
}

TEST_CASE("The paper level's epidermis is tangent to the cylinder and no sphere crosses it", "[unit]") {
  const auto& p = built("paper");
  double reach_radial = 0.0, reach_axial = 0.0;
  for (std::size_t i = 0; i < p.shape.radii.size(); ++i) {
    const auto& c = p.shape.centres[i];
    reach_radial = std::max(reach_radial, std::hypot(c.x(), c.y()) + p.shape.radii[i]);
    reach_axial = std::max(reach_axial, std::abs(c.z()) + p.shape.radii[i]);
  }
  CHECK(reach_radial == Approx(5e-3).epsilon(1e-12));
  CHECK(reach_axial == Approx(10e-3).epsilon(1e-12));
  const auto e = shape_error(p, 100);
  CHECK(e.outline_protrusion_max < 1e-12);
}

TEST_CASE("The paper level's epidermis is a closed shell, and removing one sphere opens it", "[unit]") {
  const auto& p = built("paper");
  const double gap = epidermis_gap(p);
  INFO("largest mid-surface gap " << gap * 1e3 << " mm (negative: every point covered)");
  CHECK(gap < -0.1e-3);  // every mid-surface point at least 0.1 mm inside an epidermis sphere
  StalkParticle holed = p;
  holed.shape.centres.erase(holed.shape.centres.begin() + 30);
  holed.shape.radii.erase(holed.shape.radii.begin() + 30);
  holed.tissue.erase(holed.tissue.begin() + 30);
  CHECK(epidermis_gap(holed) > 0.0);
}

TEST_CASE("A shell spacing that could leave gaps is refused with the level, key and value", "[unit]") {
  auto t = test::cotton_stalk();
  t.levels[0].shell_and_core.epidermis_spacing = 1.5e-3;
  CHECK_THROWS_WITH(build_stalk(t, t.level("paper")), Catch::Contains("level 'paper'") &&
                                                          Catch::Contains("epidermis_spacing") &&
                                                          Catch::Contains("0.0015") && Catch::Contains("sqrt(2)"));
  CHECK_THROWS_WITH(t.level("fine"), Catch::Contains("no level 'fine'") && Catch::Contains("paper, medium, coarse"));
}

TEST_CASE("Volume, inertia and outline error change with the level as the resolution drops", "[physics]") {
  const double R = 5e-3, L = 20e-3, cylinder = M_PI * R * R * L;
  ShapeError e[3];
  const char* names[3] = {"paper", "medium", "coarse"};
  for (int k = 0; k < 3; ++k) {
    const auto& p = built(names[k]);
    e[k] = shape_error(p);
    // Mass is the density times the union's volume, whatever the overlaps.
    CHECK(p.mass.mass == Approx(326.0 * p.mass.volume).epsilon(1e-12));
    std::cout << "  " << names[k] << ": " << p.shape.radii.size() << " spheres, volume "
              << 100.0 * e[k].volume_relative << " %, inertia axial " << 100.0 * e[k].axial_inertia_relative
              << " % transverse " << 100.0 * e[k].transverse_inertia_relative << " %, outline protrusion "
              << e[k].outline_protrusion_max * 1e3 << " mm, indent " << e[k].outline_indent_max * 1e3
              << " mm, RMS " << e[k].outline_rms * 1e3 << " mm\n";
  }
  // The paper's shell of tangent spheres cannot fill the flat-ended cylinder: its scallops and
  // the gaps between shell and core lose a few per cent of the volume.
  CHECK(e[0].volume_relative < -0.03);
  CHECK(e[0].volume_relative > -0.08);
  // The coarser levels are solved for the cylinder's volume (bisection at 80 columns, final
  // properties at 200: the two quadratures differ by a few 1e-4).
  CHECK(std::abs(e[1].volume_relative) < 1e-3);
  CHECK(std::abs(e[2].volume_relative) < 1e-3);
  CHECK(std::abs(built("coarse").mass.volume - cylinder) / cylinder < 1e-3);
  // Their transverse moment is matched too (the end layers moved out); what is left is the
  // axial moment and the outline, which grow as the resolution drops.
  CHECK(std::abs(e[1].transverse_inertia_relative) < 1e-3);
  CHECK(std::abs(e[2].transverse_inertia_relative) < 1e-3);
  CHECK(std::abs(e[0].axial_inertia_relative) < 0.06);
  CHECK(std::abs(e[1].axial_inertia_relative) < std::abs(e[2].axial_inertia_relative));
  CHECK(e[0].outline_rms < e[1].outline_rms);
  CHECK(e[1].outline_rms < e[2].outline_rms);
  CHECK(e[0].outline_protrusion_max < e[1].outline_protrusion_max);
  CHECK(e[1].outline_protrusion_max < e[2].outline_protrusion_max);
}

TEST_CASE("Matching the transverse inertia moves the end layers out at the cost of protruding ends", "[physics]") {
  const auto t = test::cotton_stalk();
  for (const char* name : {"medium", "coarse"}) {
    Level volume_only = t.level(name);
    volume_only.layered_rings.match_transverse_inertia = false;
    const auto plain = build_stalk(t, volume_only);
    const auto& matched = built(name);
    const auto a = shape_error(plain), b = shape_error(matched);
    INFO(name << ": transverse " << a.transverse_inertia_relative << " -> " << b.transverse_inertia_relative
              << ", axial " << a.axial_inertia_relative << " -> " << b.axial_inertia_relative << ", protrusion "
              << a.outline_protrusion_max << " -> " << b.outline_protrusion_max << " m");
    CHECK(std::abs(a.volume_relative) < 1e-3);
    CHECK(std::abs(b.volume_relative) < 1e-3);
    // Volume alone draws mass in from the flat ends (end spheres touch them, rounded).
    CHECK(a.transverse_inertia_relative < -0.05);
    CHECK(std::abs(b.transverse_inertia_relative) < 1e-3);
    CHECK(std::abs(b.axial_inertia_relative) < std::abs(a.axial_inertia_relative));
    const double plain_end = plain.shape.centres.back().z() + plain.shape.radii.back();
    const double matched_end = matched.shape.centres.back().z() + matched.shape.radii.back();
    CHECK(plain_end == Approx(10e-3).epsilon(1e-9));
    CHECK(matched_end > 10e-3);
  }
}

TEST_CASE("One size factor scales the whole particle exactly: same counts, volume by f^3, inertia by f^5",
          "[unit]") {
  const auto t = test::cotton_stalk();
  for (const char* name : {"paper", "coarse"}) {
    const double f = 0.7;
    const auto& basic = built(name);
    const auto p = build_stalk(t, t.level(name), f, f);
    REQUIRE(p.shape.radii.size() == basic.shape.radii.size());
    for (std::size_t i = 0; i < p.shape.radii.size(); ++i)
      // Exact for the paper level; the solved levels agree to the solvers' tolerance (1e-6 of L).
      CHECK((p.shape.centres[i] - f * basic.shape.centres[i]).norm() < 2e-6 * f * 20e-3);
    CHECK(p.mass.volume / basic.mass.volume == Approx(f * f * f).epsilon(1e-3));
    for (int k = 0; k < 3; ++k)
      CHECK(p.mass.principal_moments[k] / basic.mass.principal_moments[k] == Approx(std::pow(f, 5)).epsilon(2e-3));
  }
}

TEST_CASE("Independent factors change diameter and length separately and keep the volume match", "[unit]") {
  const auto t = test::cotton_stalk();
  const auto p = build_stalk(t, t.level("medium"), 0.6, 0.9);
  CHECK(p.diameter == Approx(6e-3));
  CHECK(p.length == Approx(18e-3));
  CHECK(p.mass.volume / (M_PI * 9e-6 * 18e-3) == Approx(1.0).epsilon(1e-3));
  const auto q = build_stalk(t, t.level("paper"), 0.6, 0.9);
  CHECK(epidermis_gap(q) < 0.0);
  double reach = 0.0;
  for (std::size_t i = 0; i < q.shape.radii.size(); ++i)
    reach = std::max(reach, std::abs(q.shape.centres[i].z()) + q.shape.radii[i]);
  CHECK(reach == Approx(9e-3).epsilon(1e-12));
}

TEST_CASE("Size factors are uniform in [0.5, 1], one for both by default, and the seed fixes them",
          "[statistics]") {
  SizeLaw together;
  SizeLaw independent;
  independent.independent = true;
  std::mt19937_64 a(7), b(7), c(7);
  const int n = 4000;
  double sum = 0.0, sum_l = 0.0, lo = 1.0, hi = 0.0;
  bool all_equal = true;
  for (int i = 0; i < n; ++i) {
    const auto s = draw_size(together, a);
    const auto s2 = draw_size(together, b);
    all_equal = all_equal && s.diameter == s.length && s.diameter == s2.diameter;
    const auto u = draw_size(independent, c);
    sum += s.diameter;
    sum_l += u.length;
    lo = std::min({lo, s.diameter, u.diameter, u.length});
    hi = std::max({hi, s.diameter, u.diameter, u.length});
  }
  CHECK(all_equal);
  CHECK(lo >= 0.5);
  CHECK(hi <= 1.0);
  // Mean 0.75, sd of one draw 0.5 / sqrt(12); 4 sigma of the mean of n draws.
  const double tolerance = 4.0 * 0.5 / std::sqrt(12.0) / std::sqrt(n);
  CHECK(std::abs(sum / n - 0.75) < tolerance);
  CHECK(std::abs(sum_l / n - 0.75) < tolerance);
  std::mt19937_64 d(7);
  const auto first = draw_size(independent, d);
  CHECK(first.diameter != first.length);
}
