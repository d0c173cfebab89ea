// Bonds in a whole simulation: a bonded stalk at rest on a plate, a checkpoint that continues bit
// for bit through breakage and spatial sorting, renumbering by sorting and by removal.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "dem/bond/bonded_body.hpp"
#include "tests/dem/helpers.hpp"
#include "tests/dem/stalk_recipe.hpp"

using namespace calbench::dem;

namespace {

constexpr double youngs_modulus = 4.34e9;  // [Pa] Table 1 (Liu et al., cotton stalk)

material::PairParameters stalk_pair() {
  material::PairParameters p;  // Table 1's stalk-steel values
  p.restitution = 0.56;
  p.sliding_friction = 0.62;
  p.rolling_friction = 0.16;
  return p;
}

// Softer than the calibrated cotton-stalk bond (data/particles/cotton_stalk.toml, [bond]) so that
// the time step is that of the contacts, not of the bonds, and these tests take seconds.
bond::BondParameters stalk_bond(double strength = INFINITY) {
  bond::BondParameters b;
  b.normal_stiffness = 5e9;
  b.shear_stiffness = 2.5e9;
  b.critical_normal_stress = strength;
  b.critical_shear_stress = strength;
  b.damping_ratio = 0.5;
  return b;
}

// A bonded stalk of `level` lying on its side `gap` above a floor, falling at `speed`.
Simulation stalk_on_floor(const std::string& level, const bond::BondParameters& b, double gap, double speed,
                          bond::BondedBody* body = nullptr) {
  // Building a layered level solves for its radius and span (a second or so): once per level.
  static std::map<std::string, particle::StalkParticle> built;
  if (!built.count(level)) {
    const auto t = test::cotton_stalk();
    built[level] = particle::build_stalk(t, t.level(level));
  }
  const auto& p = built.at(level);
  Simulation sim(test::table(stalk_pair(), test::stalk(youngs_modulus)), contact::ContactLaw{});
  sim.add_wall(test::floor_plane());
  const Quaternion side(Eigen::AngleAxisd(0.5 * M_PI, Vec3::UnitX()));
  double lowest = 1e9;
  for (std::size_t i = 0; i < p.shape.radii.size(); ++i)
    lowest = std::min(lowest, (side * (p.shape.centres[i] - p.mass.centre)).z() - p.shape.radii[i]);
  const auto made = bond::add_bonded_stalk(sim, p, 0, b, Vec3(0, 0, gap - lowest), side, Vec3(0, 0, -speed));
  if (body) *body = made;
  const double contact_step = 0.2 * sim.rayleigh_time() * std::sqrt(made.mass_scale);
  sim.set_time_step(std::min(contact_step, 0.25 * sim.bonds().stable_time_step(sim.spheres())));
  return sim;
}

Vec3 centre_of_mass(const Simulation& sim) {
  Vec3 x = Vec3::Zero();
  double m = 0.0;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i) {
    x += sim.spheres().mass[i] * sim.spheres().position[i];
    m += sim.spheres().mass[i];
  }
  return x / m;
}

}  // namespace

TEST_CASE("A bonded stalk has the clump's mass, one body of bonds, and every touching pair bonded", "[unit]") {
  const auto t = test::cotton_stalk();
  for (const char* level : {"paper", "coarse"}) {
    const auto p = particle::build_stalk(t, t.level(level));
    Simulation sim(test::table(stalk_pair(), test::stalk(youngs_modulus)), contact::ContactLaw{});
    const auto body = bond::add_bonded_stalk(sim, p, 0, stalk_bond(), Vec3::Zero());
    double mass = 0.0;
    for (double m : sim.spheres().mass) mass += m;
    INFO(level << ": " << body.sphere_count << " spheres, " << body.bond_count << " bonds, mass " << mass * 1e3
               << " g, mass scale " << body.mass_scale);
    CHECK(mass == Approx(p.mass.mass).epsilon(1e-12));
    CHECK(body.bond_count == bond::touching_pairs(p.shape).size());
    CHECK(body.mass_scale < 1.0);  // the spheres overlap
    // The first force evaluation: no sphere pair of the stalk meets through the contact law.
    sim.compute_forces();
    CHECK(sim.pair_contact_count() == 0);
  }
}

TEST_CASE("A bonded stalk laid on a plate rests under gravity without breaking or drifting", "[physics]") {
  for (const char* level : {"coarse", "medium"}) {
    // Strength 100 kPa: a thousand times the gravity stress rho g L, far below what a contact
    // force between the bonded, overlapping spheres would cause if the bond failed to exclude it.
    Simulation sim = stalk_on_floor(level, stalk_bond(1e5), 0.0, 0.0);
    const Vec3 start = centre_of_mass(sim);
    const auto steps = static_cast<std::size_t>(0.025 / sim.time_step());
    sim.run(steps);
    const Vec3 end = centre_of_mass(sim);
    double mass = 0.0;
    for (double m : sim.spheres().mass) mass += m;
    INFO(level << ": dt " << sim.time_step() << " s, " << steps << " steps, centre of mass from " << start.transpose() * 1e3
               << " mm to " << end.transpose() * 1e3 << " mm, kinetic energy " << sim.kinetic_energy() << " J");
    CHECK(sim.broken_bond_count() == 0);
    CHECK(end.z() == Approx(start.z()).margin(0.02e-3));           // where it was laid, sunk by the contacts
    CHECK(std::hypot(end.x() - start.x(), end.y() - start.y()) < 0.05e-3);  // no sideways drift
    CHECK(sim.kinetic_energy() < 1e-6 * mass * 9.81 * 5e-3);     // at rest
  }
}

TEST_CASE("A bonded run restarted from a checkpoint continues bit for bit through breakage and sorting",
          "[unit]") {
  // A medium stalk of weak bonds hits the plate at 3 m/s 0.1 ms after the checkpoint.
  auto make = [] {
    Simulation sim = stalk_on_floor("medium", stalk_bond(6e4), 0.6e-3, 3.0);
    sim.set_spatial_sorting(true);
    return sim;
  };
  Simulation first = make();
  first.run(static_cast<std::size_t>(0.1e-3 / first.time_step()));
  const auto checkpoint = first.save_state();
  const std::size_t broken_at_checkpoint = first.broken_bond_count();
  const auto after = static_cast<std::size_t>(0.4e-3 / first.time_step());
  first.run(after);
  Simulation second = make();
  second.load_state(checkpoint);
  second.run(after);
  INFO("broken at the checkpoint " << broken_at_checkpoint << ", at the end " << first.broken_bond_count() << " of "
                                   << first.bonds().size());
  CHECK(first.broken_bond_count() > broken_at_checkpoint);
  CHECK(first.save_state() == second.save_state());
}

TEST_CASE("Spatial sorting renumbers the bonds with their spheres and changes nothing else", "[unit]") {
  auto run = [](bool sorting) {
    Simulation sim = stalk_on_floor("medium", stalk_bond(), 0.2e-3, 0.5);
    sim.set_spatial_sorting(sorting);
    sim.run(2000);
    return sim;
  };
  const Simulation plain = run(false), sorted = run(true);
  std::map<std::uint64_t, std::size_t> plain_index;
  for (std::size_t i = 0; i < plain.spheres().size(); ++i) plain_index[plain.spheres().id[i]] = i;
  bool renumbered = false;
  double worst = 0.0;
  for (std::size_t i = 0; i < sorted.spheres().size(); ++i) {
    const std::size_t p = plain_index.at(sorted.spheres().id[i]);
    renumbered = renumbered || p != i;
    worst = std::max(worst, (sorted.spheres().position[i] - plain.spheres().position[p]).norm());
  }
  // Bond k joins the same two spheres (by id) in both runs, with the same force.
  double worst_force = 0.0, largest_force = 0.0;
  for (std::size_t k = 0; k < plain.bonds().size(); ++k) {
    const auto a = plain.bonds().state(k), b = sorted.bonds().state(k);
    CHECK(plain.spheres().id[a.first] == sorted.spheres().id[b.first]);
    CHECK(plain.spheres().id[a.second] == sorted.spheres().id[b.second]);
    worst_force = std::max(worst_force, std::abs(a.normal_force - b.normal_force));
    largest_force = std::max(largest_force, std::abs(a.normal_force));
  }
  INFO("largest position difference " << worst << " m, normal force difference " << worst_force << " of "
                                      << largest_force << " N");
  CHECK(renumbered);
  CHECK(worst < 1e-12);
  CHECK(worst_force < 1e-6 * largest_force);
}

TEST_CASE("Removing spheres removes their bonds and renumbers the others", "[unit]") {
  Simulation sim(test::table(stalk_pair(), test::stalk(youngs_modulus)), contact::ContactLaw{});
  sim.set_gravity(Vec3::Zero());
  // Two bonded pairs, one at x = 0 and one at x = 1 m; the first is stretched apart slowly.
  for (double x : {0.0, 1.0}) {
    sim.add_sphere(Vec3(x, 0, 0), 1e-3, 0);
    sim.add_sphere(Vec3(x + 2e-3, 0, 0), 1e-3, 0, Vec3(0.01, 0, 0));
  }
  sim.add_bond(0, 1, stalk_bond());
  sim.add_bond(2, 3, stalk_bond());
  sim.set_time_step(0.25 * sim.bonds().stable_time_step(sim.spheres()));
  sim.run(2);  // less than a quarter of the pair's period: the bonds are still stretching
  const double pull = sim.bonds().state(1).normal_force;
  REQUIRE(pull < 0.0);
  CHECK(sim.remove_outside(Box{Vec3(0.5, -1, -1), Vec3(2, 1, 1)}) == 2);
  REQUIRE(sim.bonds().size() == 1);
  const auto st = sim.bonds().state(0);
  CHECK(st.first == 0);
  CHECK(st.second == 1);
  CHECK(st.normal_force == pull);
  sim.run(1);  // and it still pulls the remaining pair together
  CHECK(sim.spheres().force[1].x() < 0.0);
}
