// Whole-system behaviour: a settling pile, thread-count independence, checkpoints, neutral
// models, and the refusals a user meets first (time step, pair table, model names).
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/integrate/time_step.hpp"
#include "dem/particles/insertion.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3, container = 0.025;

walls::Wall container_wall() {
  walls::Wall w;
  walls::Cylinder c;
  c.radius = container;
  c.axial_min = 0.0;
  w.shape = c;
  w.material = 1;
  return w;
}

/// `count` spheres rained into a 50 mm cylinder with a floor, scale uniform 0.5-1 (the paper's).
Simulation pile(std::size_t count, std::uint64_t seed, const contact::ContactLaw& l = contact::ContactLaw{},
                double rolling_friction = 0.16) {
  material::PairParameters pair;
  pair.restitution = 0.45;
  pair.sliding_friction = 0.47;
  pair.rolling_friction = rolling_friction;
  Simulation sim(test::table(pair), l);
  sim.add_wall(test::floor_plane());
  sim.add_wall(container_wall());
  particles::InsertionRegion region;
  region.lo = Vec3(0, 0, 0.0);
  region.hi = Vec3(0, 0, 0.12);
  region.cylinder_radius = container;
  const auto placed = particles::random_placements(region, {radius, 0.5, 1.0}, count, seed);
  REQUIRE(placed.size() == count);
  for (const auto& p : placed) sim.add_sphere(p.position, p.radius, 0);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  return sim;
}

double max_speed(const Simulation& sim) {
  double v = 0.0;
  for (const auto& u : sim.spheres().velocity) v = std::max(v, u.norm());
  return v;
}

}  // namespace

TEST_CASE("A pile settling in a cylinder loses its energy, stays bounded and keeps every sphere inside",
          "[physics]") {
  Simulation sim = pile(400, 7);
  double peak_energy = 0.0;
  const std::size_t block = static_cast<std::size_t>(0.01 / sim.time_step());
  for (int b = 0; b < 80; ++b) {  // 0.8 s
    sim.run(block);
    peak_energy = std::max(peak_energy, sim.kinetic_energy());
    REQUIRE(max_speed(sim) < 2.0);  // free fall from 0.12 m reaches 1.5 m/s
  }
  CHECK(sim.kinetic_energy() < 1e-4 * peak_energy);
  CHECK(sim.coordination_number() > 3.0);
  for (std::size_t i = 0; i < sim.spheres().size(); ++i) {
    const Vec3& x = sim.spheres().position[i];
    const double r = sim.spheres().radius[i];
    CHECK(x.z() > 0.9 * r);
    CHECK(std::hypot(x.x(), x.y()) < container - 0.9 * r);
  }
  // The floor carries the weight of the pile once it is still.
  double weight = 0.0;
  for (double m : sim.spheres().mass) weight += 9.81 * m;
  CHECK(-sim.wall_force(0).z() == Approx(weight).epsilon(0.02));
}

TEST_CASE("Forces do not depend on the number of threads beyond round-off, and repeat exactly", "[unit]") {
  Simulation base = pile(600, 11);
  base.run(static_cast<std::size_t>(0.15 / base.time_step()));  // a packed, colliding state
  const auto state = base.save_state();
  auto advance = [&](int threads) {
    Simulation sim = pile(600, 11);
    sim.load_state(state);
    sim.set_threads(threads);
    sim.run(200);
    return sim;
  };
  const Simulation one = advance(1), two = advance(2), two_again = advance(2);
  REQUIRE(one.pair_contact_count() > 300);
  double worst = 0.0;
  for (std::size_t i = 0; i < one.spheres().size(); ++i)
    worst = std::max(worst, (one.spheres().position[i] - two.spheres().position[i]).norm());
  CHECK(worst < 1e-12);  // [m]; spheres are 1.25-2.5 mm
  CHECK(two.save_state() == two_again.save_state());
}

TEST_CASE("A run restarted from a checkpoint continues bit for bit", "[unit]") {
  Simulation first = pile(300, 3);
  first.run(500);
  const auto checkpoint = first.save_state();
  first.run(700);
  Simulation second = pile(300, 3);
  second.load_state(checkpoint);
  second.run(700);
  CHECK(first.step_count() == second.step_count());
  CHECK(first.save_state() == second.save_state());
}

TEST_CASE("Neutral models change nothing: rolling none equals cdt with mu_r = 0, cohesion none equals linear at 0",
          "[unit]") {
  auto run = [](const std::string& rolling, const std::string& cohesion) {
    Simulation sim = pile(200, 5, test::law("hertz", "hertz_mindlin", "mindlin", rolling, cohesion), 0.0);
    sim.run(800);
    return sim.save_state();
  };
  const auto baseline = run("none", "none");
  for (const char* rolling : {"cdt", "edem_standard", "rvd", "liggghts_cdt"}) {
    INFO(rolling);
    CHECK(run(rolling, "none") == baseline);
  }
  CHECK(run("none", "linear") == baseline);
  CHECK(run("none", "jkr") == baseline);
}

TEST_CASE("The Rayleigh time matches EDEM's formula for the paper's stalk", "[unit]") {
  const auto m = test::stalk();
  // pi R sqrt(rho/G) / (0.1631 nu + 0.8766), R = 2.5 mm, rho = 326, G = 1e7/2.7, nu = 0.35
  const double expected = M_PI * 2.5e-3 * std::sqrt(326.0 / (1e7 / 2.7)) / (0.1631 * 0.35 + 0.8766);
  CHECK(integrate::rayleigh_time(2.5e-3, m.density, m.shear_modulus(), m.poisson_ratio) ==
        Approx(expected).epsilon(1e-14));
  CHECK(expected == Approx(7.895e-5).epsilon(1e-3));
}

TEST_CASE("An unstable time step is refused with the reason", "[unit]") {
  const auto too_long = integrate::check_time_step(2e-4, 1e-4, 1e-2);
  CHECK_FALSE(too_long.stable);
  CHECK_THAT(too_long.reason, Catch::Contains("200% of the Rayleigh time"));
  const auto too_coarse = integrate::check_time_step(5e-5, 1e-4, 2e-4);
  CHECK_FALSE(too_coarse.stable);
  CHECK_THAT(too_coarse.reason, Catch::Contains("only 4 steps"));
  CHECK(integrate::check_time_step(2e-5, 1e-4, 1e-3).stable);
}

TEST_CASE("A pair table with a missing pair names the two materials", "[unit]") {
  material::PairTable t;
  t.add_material(test::stalk());
  t.add_material({"steel", 7850.0, 2e11, 0.3});
  t.set_pair("stalk", "stalk", {});
  CHECK_THROWS_WITH(t.finalise(), Catch::Contains("'stalk'-'steel'"));
  CHECK_THROWS_WITH(t.set_pair("stalk", "glass", {}), Catch::Contains("unknown material 'glass'"));
  material::PairParameters bad;
  bad.restitution = 1.5;
  CHECK_THROWS_WITH(t.set_pair("stalk", "steel", bad), Catch::Contains("restitution = 1.5"));
  CHECK_THROWS_WITH(t.add_material({"glass", 2500.0, -1.0, 0.2}), Catch::Contains("youngs_modulus = -1"));
}

TEST_CASE("The pair table mixes Young's and shear moduli as eq. (2) and Mindlin do", "[unit]") {
  auto t = test::table({});
  t.finalise();
  const auto& p = t.pair(0, 0);
  CHECK(p.effective_youngs_modulus == Approx(1e7 / (2 * (1 - 0.35 * 0.35))).epsilon(1e-14));
  CHECK(p.effective_shear_modulus == Approx((1e7 / 2.7) / (2 * (2 - 0.35))).epsilon(1e-14));
  CHECK(p.damping_ratio == Approx(std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + M_PI * M_PI)));
}

TEST_CASE("Contact models are chosen by name and unknown names list the registered ones", "[unit]") {
  contact::ContactLaw l;
  contact::select_model(l, "rolling", "epsd", {{"viscous_damping_ratio", 0.5}});
  CHECK(std::get<contact::rolling::EpsdRolling>(l.rolling).viscous_damping_ratio == 0.5);
  CHECK(l.describe() == "normal=hertz damping=hertz_mindlin tangential=mindlin rolling=epsd cohesion=none");
  CHECK_THROWS_WITH(contact::select_model(l, "rolling", "cdtt"), Catch::Contains("registered: edem_standard, edem_element, rvd, liggghts_cdt, cdt, epsd, none"));
  CHECK_THROWS_WITH(contact::select_model(l, "rollin", "cdt"), Catch::Contains("unknown contact axis 'rollin'"));
  CHECK_THROWS_WITH(contact::select_model(l, "rolling", "epsd", {{"viscous_damping_ratio", -1.0}}),
                    Catch::Contains("viscous_damping_ratio = -1"));
  for (const auto& axis : contact::axis_names()) {
    bool has_none = false;
    for (const auto& m : contact::models_of(axis)) has_none = has_none || m.name == "none";
    CHECK(has_none);
  }
}

TEST_CASE("Spheres outside a box are deleted and the run goes on", "[unit]") {
  Simulation sim = pile(100, 2);
  sim.run(100);
  const std::size_t before = sim.spheres().size();
  const std::size_t removed = sim.remove_outside({Vec3(-1, -1, -1), Vec3(1, 1, 0.06)});
  CHECK(removed > 0);
  CHECK(sim.spheres().size() == before - removed);
  for (const auto& x : sim.spheres().position) CHECK(x.z() <= 0.06);
  sim.run(100);
  CHECK(max_speed(sim) < 2.0);
}

TEST_CASE("Insertion is reproducible from its seed and never overlaps", "[unit]") {
  particles::InsertionRegion region;
  region.hi = Vec3(0.03, 0.03, 0.03);
  const auto a = particles::random_placements(region, {1e-3, 0.5, 1.0}, 500, 42);
  const auto b = particles::random_placements(region, {1e-3, 0.5, 1.0}, 500, 42);
  const auto c = particles::random_placements(region, {1e-3, 0.5, 1.0}, 500, 43);
  REQUIRE(a.size() == 500);
  CHECK(a[17].position == b[17].position);
  CHECK(a[17].position != c[17].position);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].scale >= 0.5);
    CHECK(a[i].scale <= 1.0);
    for (std::size_t j = i + 1; j < a.size(); ++j)
      if ((a[i].position - a[j].position).norm() < a[i].radius + a[j].radius) FAIL("overlap " << i << " " << j);
  }
}

TEST_CASE("Spatial sorting renumbers spheres but leaves the motion unchanged beyond round-off", "[unit]") {
  Simulation plain = pile(500, 13), sorted = pile(500, 13);
  sorted.set_spatial_sorting(true);
  plain.run(1500);
  sorted.run(1500);
  REQUIRE(plain.neighbour_list_builds() > 1);
  std::vector<Vec3> by_id(plain.spheres().size());
  for (std::size_t i = 0; i < sorted.spheres().size(); ++i) by_id[sorted.spheres().id[i]] = sorted.spheres().position[i];
  bool renumbered = false;
  double worst = 0.0;
  for (std::size_t i = 0; i < plain.spheres().size(); ++i) {
    renumbered = renumbered || sorted.spheres().id[i] != i;
    worst = std::max(worst, (plain.spheres().position[plain.spheres().id[i]] - by_id[plain.spheres().id[i]]).norm());
  }
  CHECK(renumbered);
  CHECK(worst < 1e-12);
}
