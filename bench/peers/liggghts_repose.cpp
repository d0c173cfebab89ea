#include "bench/peers/liggghts_repose.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bench/version.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/particle/stalk.hpp"

namespace calbench::peers::liggghts {
namespace {

/// A number as LIGGGHTS reads it back: 10 significant digits, no trailing noise.
std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

/// The cylinder of section 2.4.1 as an ASCII STL: a closed tube of `facets` flat sides from z = 0 to
/// `height`, open at both ends, each side two triangles; the sides are tangent to the circle of
/// `radius` at their middles (calbench's own mesh cylinder, bench/lab/repose.cpp). LIGGGHTS meshes
/// touch particles on both faces, so stalks outside the lifted tube meet it too.
std::string tube_stl(double radius, double height, int facets) {
  const double r = radius / std::cos(M_PI / facets);
  std::ostringstream stl;
  stl.precision(10);
  stl << "solid cylinder\n";
  auto triangle = [&](double nx, double ny, const double (&a)[3], const double (&b)[3], const double (&c)[3]) {
    stl << "  facet normal " << nx << ' ' << ny << " 0\n    outer loop\n";
    for (const auto* p : {&a, &b, &c}) stl << "      vertex " << (*p)[0] << ' ' << (*p)[1] << ' ' << (*p)[2] << '\n';
    stl << "    endloop\n  endfacet\n";
  };
  for (int k = 0; k < facets; ++k) {
    const double a0 = 2.0 * M_PI * k / facets, a1 = 2.0 * M_PI * (k + 1) / facets, mid = 0.5 * (a0 + a1);
    const double p0[3] = {r * std::cos(a0), r * std::sin(a0), 0.0}, p1[3] = {r * std::cos(a1), r * std::sin(a1), 0.0};
    const double q0[3] = {p0[0], p0[1], height}, q1[3] = {p1[0], p1[1], height};
    triangle(std::cos(mid), std::sin(mid), p0, p1, q1);
    triangle(std::cos(mid), std::sin(mid), p0, q1, q0);
  }
  stl << "endsolid cylinder\n";
  return stl.str();
}

}  // namespace

std::uint32_t next_prime(std::uint32_t n) {
  auto prime = [](std::uint32_t m) {
    if (m < 2) return false;
    for (std::uint32_t d = 2; static_cast<std::uint64_t>(d) * d <= m; ++d)
      if (m % d == 0) return false;
    return true;
  };
  while (!prime(n)) ++n;
  return n;
}

ReposeExport export_repose(const lab::repose::Setup& s, const ReposeExportOptions& options) {
  if (options.size_classes < 1 || options.size_classes > 100)
    throw std::invalid_argument("--size-classes " + std::to_string(options.size_classes) + ": expected 1 to 100");
  if (s.cohesion != "none")
    throw std::invalid_argument("key 'contact.cohesion': expected \"none\" for a LIGGGHTS export (the input writes "
                                "Hertz-Mindlin without cohesion), got \"" + s.cohesion + "\"");
  if (s.stalk_template.size_law.independent)
    throw std::invalid_argument("the stalk template's size law draws diameter and length apart (independent = true): "
                                "the export's size classes scale the whole stalk by one factor");
  if (!s.piles_from.empty())
    throw std::invalid_argument(s.piles_from_where + ": key 'measurement.piles_from': expected none: the export "
                                "writes a simulation, not a re-measurement");

  ReposeExport out;
  const auto& law = s.stalk_template.size_law;
  const auto unit = dem::particle::build_stalk(s.stalk_template, s.stalk_template.level(s.level), 1.0, 1.0);
  const auto& radii = unit.shape.radii;
  out.spheres_per_stalk = static_cast<int>(radii.size());
  const double unit_smallest = *std::min_element(radii.begin(), radii.end());
  // The time step as simulate() sets it: the Rayleigh time of the smallest sphere any stalk can have.
  out.rayleigh_time = dem::integrate::rayleigh_time(unit_smallest * law.min_factor, s.stalk.density,
                                                    s.stalk.shear_modulus(), s.stalk.poisson_ratio);
  out.time_step = s.time_step_fraction * out.rayleigh_time;
  const int k_classes = options.size_classes;
  for (int k = 0; k < k_classes; ++k) {
    const double f = k_classes == 1 ? 0.5 * (law.min_factor + law.max_factor)
                                    : law.min_factor + (law.max_factor - law.min_factor) * k / (k_classes - 1);
    out.size_factors.push_back(f);
    out.class_smallest_radius.push_back(unit_smallest * f);
  }

  // Seeds: LIGGGHTS wants distinct primes above 10000 for its templates and distributions.
  const std::uint32_t base = 100000u + 1000u * static_cast<std::uint32_t>(options.seed % 1000000u);
  std::uint32_t p = base;
  for (int k = 0; k < k_classes + 1; ++k) {
    p = next_prime(p + 1);
    out.seeds.push_back(p);
  }

  const double dt = out.time_step;
  auto steps = [&](double t) { return static_cast<long long>(std::llround(t / dt)); };
  out.settle_steps = steps(s.settle_time);
  out.lift_steps = steps(s.total_time - s.settle_time);
  // The factory fills at 0, interval, 2 interval ... while the settling lasts, as simulate() does.
  out.batch_steps = std::max(1LL, steps(s.insertion_interval));
  out.batches = std::max(1LL, static_cast<long long>(std::ceil(s.settle_time / s.insertion_interval - 1e-9)));
  out.settle_steps = std::max(out.settle_steps, out.batches * out.batch_steps);
  const long long rest_steps = out.settle_steps - out.batches * out.batch_steps;
  // One seed per factory batch (fix insert/pack, too, takes only primes above 10000).
  std::vector<std::uint32_t> insert_seeds;
  p = next_prime(1000000000u + 1000u * static_cast<std::uint32_t>(options.seed % 1000000u));
  for (long long b = 0; b < out.batches; ++b) {
    insert_seeds.push_back(p);
    out.seeds.push_back(p);
    p = next_prime(p + 1);
  }
  const double cyl_r = 0.5 * s.cylinder_diameter, keep_r = 0.5 * s.chassis_diameter;
  const double box_top = s.cylinder_height + s.lift_speed * (s.total_time - s.settle_time) + 0.05;
  const int buried = static_cast<int>(radii.size() - lab::repose::contact_spheres(unit.shape, s.buried_margin).radii.size());

  std::ostringstream in;
  in << "# The angle-of-repose test of calbench (bench/lab/repose.hpp) as a LIGGGHTS 3.8 input: the\n"
        "# cylinder-lifting test of Liu et al., \"Calibration and Test of Contact Parameters between Chopped\n"
        "# Cotton Stalks Using Response Surface Methodology\" (open access): apparatus 2.4.1, procedure 2.4.2,\n"
        "# materials Table 1, stalk-stalk factors X1-X3 Table 2. Written by `calbench peer export liggghts`\n"
        "# (calbench " << calbench::version << ") from data/lab/repose.toml"
     << (options.provenance.empty() ? std::string() : " with " + options.provenance) << ", seed " << options.seed
     << ".\n#\n"
        "# Run:      liggghts -in in.repose          (in this folder; it reads cylinder.stl, writes final.dump)\n"
        "#           shorter: -var BATCHES 2 -var REST_STEPS 0 -var LIFT_STEPS 1000\n"
        "# Measure:  calbench pile measure final.dump --format liggghts"
     << (options.provenance.find("--quick") != std::string::npos ? " --quick" : "") << "\n#\n"
        "# What this input reproduces of calbench's repose test, and what it does not:\n"
        "# - Rolling friction: LIGGGHTS has no EDEM standard law; `rolling_friction cdt` is calbench's\n"
        "#   `--set contact.rolling=liggghts_cdt` at the same coefficient (dem/contact/rolling/liggghts_cdt.hpp).\n"
        "#   This config's contact.rolling is \"" << s.rolling_model << "\".\n"
        "# - Chassis: none. The stalks fall on the bare steel floor (z = 0), as calbench runs with\n"
        "#   `--set apparatus.chassis=none`; this config's apparatus.chassis is \"" << s.chassis << "\".\n"
        "# - Phases: fixed times, settling " << num(s.settle_time) << " s then the lift to " << num(s.total_time)
     << " s, as calbench runs with\n"
        "#   `--set procedure.rest_ends_phases=false` (calbench ends a phase early once the stalks are at rest).\n"
        "# - Sizes: the size law " << num(law.min_factor) << "-" << num(law.max_factor)
     << " x (section 2.2.2) as " << k_classes << " classes of equal number weight; calbench draws each\n"
        "#   stalk's factor from the continuous law.\n"
        "# - Cylinder: a " << s.cylinder_facets << "-facet STL tube (calbench's `--set apparatus.lifted_cylinder=mesh`"
        " in one piece);\n"
        "#   calbench's default is the exact two-sided cylinder.\n"
        "# - Contacts: LIGGGHTS' own Hertz-Mindlin damping from the restitution; every sphere of a stalk takes\n"
     << (buried == 0 ? "#   part, as in calbench (none of this stalk's is buried). The steel's\n"
                     : "#   part (calbench leaves out the " + std::to_string(buried) +
                           " buried ones of each stalk, which touch nothing). The steel's\n")
     << "#   density (" << num(s.steel.density) << " kg/m^3) is not used: the floor and the cylinder are walls.\n"
        "# - Factory: fix insert/pack places stalks by their bounding spheres, every insertion_interval until\n"
        "#   the count is in; calbench's factory places them by its own overlap test.\n\n";

  in << "# ---- Simulation box (section 2.4.1): the floor disc of the chassis' diameter, and room for the\n"
        "#      lifted cylinder. Stalks that leave it are lost, as calbench removes those beyond the chassis.\n"
        "atom_style      granular\n"
        "atom_modify     map array\n"
        "boundary        f f f\n"
        "newton          off\n"
        "communicate     single vel yes\n"
        "units           si\n"
     << "region          domain block " << num(-keep_r) << ' ' << num(keep_r) << ' ' << num(-keep_r) << ' ' << num(keep_r)
     << " -0.01 " << num(box_top) << " units box\n"
        "create_box      2 domain\n"
     << "neighbor        " << num(s.skin) << " bin\n"
        "neigh_modify    delay 0\n\n";

  in << "# ---- Materials (Table 1): atom type 1 = stalk, 2 = steel. The stalk's Young's modulus is the\n"
        "#      config's particles.youngs_modulus (Table 1 prints " << num(s.table1_stalk_youngs_modulus)
     << " Pa; reduced as a time-scale knob).\n"
     << (std::min(s.stalk.youngs_modulus, s.steel.youngs_modulus) < 5e6 ? "soft_particles  yes    # LIGGGHTS takes E < 5e6 Pa in SI units only when told\n" : "")
     << (std::max(s.stalk.youngs_modulus, s.steel.youngs_modulus) > 1e9 ? "hard_particles  yes    # and E > 1e9 Pa (the steel's)\n" : "")
     << "fix m1 all property/global youngsModulus peratomtype " << num(s.stalk.youngs_modulus) << ' '
     << num(s.steel.youngs_modulus) << '\n'
     << "fix m2 all property/global poissonsRatio peratomtype " << num(s.stalk.poisson_ratio) << ' '
     << num(s.steel.poisson_ratio) << '\n';
  // Pairs (2.3.3-2.3.5, Table 1; stalk-stalk X1-X3, Table 2): 1-1 stalk-stalk, 1-2 and 2-1
  // stalk-steel; 2-2 never meets (no steel particle) and takes the stalk-steel values.
  auto pair_line = [&](const char* name, double stalk_stalk, double stalk_steel) {
    in << "fix " << name << " peratomtypepair 2 " << num(stalk_stalk) << ' ' << num(stalk_steel) << ' '
       << num(stalk_steel) << ' ' << num(stalk_steel) << '\n';
  };
  in << "# ---- Pair table (Table 1 stalk-steel; Table 2 X1 restitution, X2 static friction, X3 rolling\n"
        "#      friction of stalk-stalk): matrix 1-1 1-2 2-1 2-2, 2-2 unused.\n";
  pair_line("m3 all property/global coefficientRestitution", s.stalk_stalk.restitution, s.stalk_steel.restitution);
  pair_line("m4 all property/global coefficientFriction", s.stalk_stalk.sliding_friction, s.stalk_steel.sliding_friction);
  pair_line("m5 all property/global coefficientRollingFriction", s.in_contact(s.stalk_stalk).rolling_friction,
            s.in_contact(s.stalk_steel).rolling_friction);
  in << "pair_style      gran model hertz tangential history rolling_friction cdt\n"
        "pair_coeff      * *\n\n";

  in << "# ---- Time step (section 2.4.2): " << num(s.time_step_fraction) << " x the Rayleigh time "
     << num(out.rayleigh_time) << " s of the smallest sphere,\n"
        "#      radius " << num(unit_smallest * law.min_factor) << " m (the " << s.level << " stalk's smallest sphere x "
     << num(law.min_factor) << "), as calbench computes it.\n"
     << "timestep        " << num(dt) << "\n"
        "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n\n";

  in << "# ---- Apparatus (section 2.4.1): the steel floor at z = 0 and the steel cylinder, "
     << num(s.cylinder_diameter) << " m across and " << num(s.cylinder_height) << " m high,\n"
        "#      standing on it (cylinder.stl).\n"
        "fix floor all wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0\n"
        "fix cyl all mesh/surface file cylinder.stl type 2\n"
        "fix tube all wall/gran model hertz tangential history rolling_friction cdt mesh n_meshes 1 meshes cyl\n\n";

  in << "# ---- Stalks (section 2.2.2, Figure 3): the " << s.level << " level, " << out.spheres_per_stalk
     << " spheres, " << num(s.stalk_template.length) << " m x " << num(s.stalk_template.diameter)
     << " m, density " << num(s.stalk.density) << " kg/m^3,\n"
        "#      at " << k_classes << " size classes of the law " << num(law.min_factor) << "-" << num(law.max_factor)
     << " x, each the unit stalk scaled (centres x y z and radius per sphere, m).\n";
  for (int k = 0; k < k_classes; ++k) {
    const double f = out.size_factors[static_cast<std::size_t>(k)];
    in << "# class " << k + 1 << ": factor " << num(f) << "\n"
       << "fix pts" << k + 1 << " all particletemplate/multisphere " << out.seeds[static_cast<std::size_t>(k)]
       << " atom_type 1 density constant " << num(s.stalk.density) << " nspheres " << out.spheres_per_stalk
       << " ntry 1000000 spheres";
    for (std::size_t i = 0; i < radii.size(); ++i) {
      const auto& c = unit.shape.centres[i];
      in << " &\n    " << num(f * c.x()) << ' ' << num(f * c.y()) << ' ' << num(f * c.z()) << ' ' << num(f * radii[i]);
    }
    in << " &\n    type " << k + 1 << '\n';
  }
  in << "fix pdd all particledistribution/discrete/numberbased " << out.seeds[static_cast<std::size_t>(k_classes)] << ' '
     << k_classes;
  for (int k = 0; k < k_classes; ++k) in << " pts" << k + 1 << ' ' << num(1.0 / k_classes);
  in << "\nfix ms all multisphere\n\n";

  in << "# ---- Factory (section 2.4.2, particle generation): a region at the top of the cylinder, "
     << num(s.insertion_depth) << " m deep;\n"
        "#      every " << num(s.insertion_interval) << " s (" << out.batch_steps
     << " steps) it is filled with stalks at random orientation until " << s.count << " are in.\n"
     << "variable        COUNT equal " << s.count << "\n"
     << "variable        BATCHES index " << out.batches << "\n"
     << "variable        BATCH_STEPS equal " << out.batch_steps << "\n"
     << "variable        REST_STEPS index " << rest_steps << "\n"
     << "variable        LIFT_STEPS index " << out.lift_steps << "\n"
     << "variable        iseed index";
  for (std::size_t b = 0; b < insert_seeds.size(); ++b) in << (b % 8 == 0 && b ? " &\n   " : "") << ' ' << insert_seeds[b];
  in << "\n"
     << "variable        stalks equal atoms/" << out.spheres_per_stalk << "\n"
     << "variable        left equal v_COUNT-v_stalks\n"
     << "region          factory cylinder z 0.0 0.0 " << num(cyl_r) << ' ' << num(s.cylinder_height - s.insertion_depth)
     << ' ' << num(s.cylinder_height) << " units box\n"
        "thermo_style    custom step time atoms ke v_stalks\n"
        "thermo_modify   lost ignore norm no\n"
     << "thermo          " << std::max(1LL, out.batch_steps) << "\n\n";

  in << "# ---- Procedure (section 2.4.2): generation and settling, " << num(s.settle_time) << " s ("
     << out.settle_steps << " steps).\n"
        "variable        batch loop ${BATCHES}\n"
        "label           fill\n"
        "if \"${left} > 0\" then &\n"
     << "  \"fix ins all insert/pack seed ${iseed} distributiontemplate pdd "
        "orientation random insert_every once overlapcheck yes all_in yes particles_in_region ${left} region factory\" &\n"
        "  \"run ${BATCH_STEPS}\" \"unfix ins\" &\n"
        "else \"run ${BATCH_STEPS}\"\n"
        "next            iseed\n"
        "next            batch\n"
        "jump            SELF fill\n"
        "if \"${REST_STEPS} > 0\" then \"run ${REST_STEPS}\"\n"
        "print           \"CALBENCH settled: ${stalks} stalks at t = $(time) s\"\n\n";

  in << "# ---- Procedure (section 2.4.2): the cylinder lifted at " << num(s.lift_speed) << " m/s until "
     << num(s.total_time) << " s (" << out.lift_steps << " steps).\n"
     << "fix lift all move/mesh mesh cyl linear 0.0 0.0 " << num(s.lift_speed) << "\n"
        "run             ${LIFT_STEPS}\n"
        "print           \"CALBENCH lifted: ${stalks} stalks at t = $(time) s\"\n\n";

  in << "# ---- The pile (section 2.4.1): every sphere at the end, for `calbench pile measure --format liggghts`.\n"
        "write_dump      all custom final.dump id type x y z radius modify format \"%d %d %.10g %.10g %.10g %.10g\"\n";

  out.files.push_back({"in.repose", in.str()});
  out.files.push_back({"cylinder.stl", tube_stl(cyl_r, s.cylinder_height, s.cylinder_facets)});
  return out;
}

}  // namespace calbench::peers::liggghts
