// `calbench run compression`: the plate compression test of section 2.3.2 of the paper (Liu et al.,
// "Calibration and Test of Contact Parameters between Chopped Cotton Stalks Using Response Surface
// Methodology", open access) as a lab test over the procedure of bench/lab/compression.hpp. The
// bonded stalk, 20 mm x 10 mm, stands between two steel plates; the upper plate comes down at a
// constant speed; eq. (6) gives E from F, l0, S and dl and nu from dl and dd, over 20 repeats.
//
// Loading rate: the paper's 5 mm/min would take 48 s, 2e9 steps of 2e-8 s. The plates move
// thousands of times faster here, and the result shows that this does not matter by two
// measures: the kinetic energy of the stalk against the work done at the end of the fit window,
// and a sweep of plate speeds over which E and nu must level off.
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bench/lab/compression.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/particle/stalk_template.hpp"
#include "imaging/line_fit.hpp"

namespace calbench::lab::compression {

using dem::Quaternion;
using dem::Vec3;

namespace {

constexpr double degree = M_PI / 180.0;

// Plate-to-plate distance of `stalk` turned by `q`: where run_compression puts the plates.
double plate_gap(const dem::particle::StalkParticle& stalk, const Quaternion& q) {
  double low = INFINITY, high = -INFINITY;
  for (std::size_t k = 0; k < stalk.shape.radii.size(); ++k) {
    const double z = (q * (stalk.shape.centres[k] - stalk.mass.centre)).z();
    low = std::min(low, z - stalk.shape.radii[k]);
    high = std::max(high, z + stalk.shape.radii[k]);
  }
  return high - low;
}

}  // namespace

Quaternion Pose::orientation() const {
  return Quaternion(Eigen::AngleAxisd(tilt, Vec3::UnitX()) * Eigen::AngleAxisd(roll, Vec3::UnitZ()));
}

Pose draw_pose(const Settings& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Pose p;
  // Uniform over the cone's solid angle: cos(tilt) uniform in [cos(tilt_max), 1].
  p.tilt = std::acos(1.0 - uniform(rng) * (1.0 - std::cos(s.tilt_max)));
  p.roll = 2.0 * M_PI * uniform(rng);
  return p;
}

Settings read_settings(const config::Table& root) {
  Settings s;
  const auto& t1 = paper::load_paper_data().table1;
  s.repeats = static_cast<int>(root.integer("repeats"));
  if (s.repeats < 1 || s.repeats > 10000)
    throw std::invalid_argument(root.where("repeats") + ": key 'repeats': expected 1 to 10000, got " +
                                std::to_string(s.repeats));

  const auto specimen = root.table("specimen");
  auto stalk = particle::load_stalk_template(specimen.string("template"));
  s.template_name = stalk.name;
  s.level = specimen.string("level");
  dem::particle::Level level;
  try {
    level = stalk.level(s.level);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(specimen.where("level") + ": key 'specimen.level': " + e.what());
  }
  s.tilt_max = degree * specimen.number_in("tilt_max_deg", 0.0, 30.0);
  const std::string bond_file = specimen.string("bond");
  try {
    s.record = load_bond_record(bond_file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(specimen.where("bond") + ": key 'specimen.bond': " + e.what());
  }

  const auto material = root.table("material");
  s.youngs_modulus_factor = material.number_in("youngs_modulus_factor", 1e-6, 1.0);
  stalk.density = material.number_in("particle_density", 1.0, 1e5, t1.stalk_density);
  auto& b = s.base;
  b.stalk = dem::particle::build_stalk(stalk, level);  // after the density: its mass depends on it
  const double f = s.youngs_modulus_factor;
  b.stalk_material = {"stalk", stalk.density,
                      f * material.number_in("particle_youngs_modulus", 1e3, 1e13, t1.stalk_youngs_modulus),
                      material.number_in("particle_poisson_ratio", 0.0, 0.49, t1.stalk_poisson_ratio)};
  b.plate_material = {"steel", material.number_in("plate_density", 1.0, 1e5, t1.steel_density),
                      f * material.number_in("plate_youngs_modulus", 1e3, 1e13, t1.steel_youngs_modulus),
                      material.number_in("plate_poisson_ratio", 0.0, 0.49, t1.steel_poisson_ratio)};

  const auto contact = root.table("contact");
  b.stalk_plate.restitution = contact.number_in("restitution", 0.01, 1.0, t1.stalk_steel_restitution);
  b.stalk_plate.sliding_friction = contact.number_in("sliding_friction", 0.0, 10.0, t1.stalk_steel_static_friction);
  b.stalk_plate.rolling_friction = contact.number_in("rolling_friction", 0.0, 1.0, t1.stalk_steel_rolling_friction);

  // The template's bond unless a key overrides it; the stiffnesses then take the factor.
  const auto bond = root.table("bond");
  const auto& specs = dem::bond::BondParameters::parameters;
  double* values[] = {&b.bond.normal_stiffness,       &b.bond.shear_stiffness,       &b.bond.radius_multiplier,
                      &b.bond.critical_normal_stress, &b.bond.critical_shear_stress, &b.bond.damping_ratio};
  const double recorded[] = {s.record.bond.normal_stiffness,       s.record.bond.shear_stiffness,
                             s.record.bond.radius_multiplier,      s.record.bond.critical_normal_stress,
                             s.record.bond.critical_shear_stress,  s.record.bond.damping_ratio};
  for (std::size_t k = 0; k < specs.size(); ++k)
    *values[k] = bond.number_in(std::string(specs[k].name), specs[k].minimum, specs[k].maximum, recorded[k]);
  // Stresses scale with the stiffnesses, so strengths do too: the whole curve is then f times
  // the unscaled one at sqrt(f) times the speed (see data/lab/compression.toml).
  b.bond.normal_stiffness *= f;
  b.bond.shear_stiffness *= f;
  b.bond.critical_normal_stress *= f;
  b.bond.critical_shear_stress *= f;

  const auto loading = root.table("loading");
  s.displacement = 1e-3 * loading.number_in("displacement_mm", 1e-4, 0.5 * stalk.length * 1e3);
  s.plate_speed = loading.number_in("plate_speed", 1e-6, 1e3);
  b.time_step_fraction = loading.number_in("time_step_fraction", 1e-3, 2.0);
  b.records = static_cast<int>(loading.integer("records"));
  if (b.records < 10 || b.records > 1000000)
    throw std::invalid_argument(loading.where("records") + ": key 'loading.records': expected 10 to 1000000, got " +
                                std::to_string(b.records));

  const auto fit = root.table("fit");
  s.fit_from_strain = fit.number_in("from_strain", 0.0, 0.5);
  s.fit_to_strain = fit.number_in("to_strain", 1e-5, 0.5);
  if (!(s.fit_to_strain > s.fit_from_strain))
    throw std::invalid_argument(fit.where("to_strain") + ": key 'fit.to_strain': expected more than fit.from_strain (" +
                                std::to_string(s.fit_from_strain) + "), got " + std::to_string(s.fit_to_strain));
  if (s.fit_to_strain * stalk.length > s.displacement * (1.0 + 1e-9))
    throw std::invalid_argument(fit.where("to_strain") + ": key 'fit.to_strain': the window ends beyond the loading (" +
                                std::to_string(1e3 * s.displacement) + " mm of " + std::to_string(1e3 * stalk.length) +
                                " mm); raise loading.displacement_mm or lower the window");
  // Enough records in the window for a slope.
  const double in_window = (s.fit_to_strain - s.fit_from_strain) * stalk.length / s.displacement * b.records;
  if (in_window < 5.0)
    throw std::invalid_argument(loading.where("records") + ": key 'loading.records': only " +
                                std::to_string(in_window) + " records would fall in the fit window; expected 5 or more");

  const auto sweep = root.table("rate_sweep");
  s.sweep_speeds = sweep.numbers("plate_speeds");
  for (double v : s.sweep_speeds)
    if (!(v >= 1e-6 && v <= 1e3))
      throw std::invalid_argument(sweep.where("plate_speeds") +
                                  ": key 'rate_sweep.plate_speeds': expected speeds from 1e-6 to 1e3 m/s, got " +
                                  std::to_string(v));
  std::sort(s.sweep_speeds.begin(), s.sweep_speeds.end());
  return s;
}

CompressionResult run_at(const Settings& s, const Pose& pose, double speed, double displacement, int threads) {
  CompressionTest t = s.base;
  t.orientation = pose.orientation();
  t.threads = threads;
  const double l0 = plate_gap(t.stalk, t.orientation);
  t.strain = displacement / l0;
  // run_compression times the loading in wave transits l0 / c of its stalk material.
  const double wave_speed = std::sqrt(t.stalk_material.youngs_modulus / t.stalk_material.density);
  t.loading_transits = displacement / speed * wave_speed / l0;
  t.fit_from = s.fit_from_strain * s.base.stalk.length / displacement;
  t.fit_to = std::min(1.0, s.fit_to_strain * s.base.stalk.length / displacement);
  return run_compression(t);
}

namespace {

// The record nearest the end of the fit window, and the kinetic-to-work ratio there.
const CompressionPoint& window_end(const CompressionResult& r, double end_displacement) {
  auto best = r.curve.begin();
  for (auto it = r.curve.begin(); it != r.curve.end(); ++it)
    if (std::abs(it->plate_displacement - end_displacement) < std::abs(best->plate_displacement - end_displacement))
      best = it;
  return *best;
}

double kinetic_ratio_at(const CompressionPoint& p) { return p.work > 0.0 ? p.kinetic_energy / p.work : NAN; }

/// The shape of F(dl) in one number that a testing machine's record gives as well (ours, not in the
/// paper): the exponent n of F = k dl^n, the least-squares slope of ln F on ln dl over the upper half
/// of the loading (dl >= dl_max / 2, F > 0). n = 1 for a linear spring through the origin, 3/2 for a
/// Hertzian contact, above 1 for a curve that stiffens as it seats (a toe), below 1 for one that
/// softens (yield, bonds breaking). NaN with fewer than 3 such records.
double force_exponent(const CompressionResult& r) {
  double d_max = 0.0;
  for (const auto& p : r.curve) d_max = std::max(d_max, p.plate_displacement);
  std::vector<double> x, y;
  for (const auto& p : r.curve)
    if (p.plate_displacement >= 0.5 * d_max && p.plate_displacement > 0.0 && p.force > 0.0) {
      x.push_back(std::log(p.plate_displacement));
      y.push_back(std::log(p.force));
    }
  if (x.size() < 3) return NAN;
  return imaging::fit_line(x, y).slope;
}

std::string curve_rows(const std::string& prefix, const CompressionResult& r, double factor) {
  std::ostringstream out;
  out.precision(8);
  for (const auto& p : r.curve)
    out << prefix << ',' << 1e3 * p.plate_displacement << ',' << 1e3 * p.specimen_shortening << ','
        << 1e6 * p.diameter_change << ',' << p.force / factor << ',' << p.kinetic_energy / factor << ','
        << p.work / factor << ',' << kinetic_ratio_at(p) << '\n';
  return out.str();
}

nlohmann::json summary_of(const std::vector<double>& v) { return summarise(v); }

LabResult run(const config::Table& config, RunContext& ctx) {
  const Settings s = read_settings(config);
  ctx.config_read();
  const double f = s.youngs_modulus_factor;
  const double length = s.base.stalk.length, fit_end = s.fit_to_strain * length;

  // Cost in steps, for the progress bar: each run's steps are its loading time over its time step.
  std::vector<double> costs;
  for (int k = 0; k < s.repeats; ++k) costs.push_back(s.displacement / s.plate_speed);
  for (double v : s.sweep_speeds) costs.push_back(fit_end / v);
  double total_cost = 0.0;
  for (double c : costs) total_cost += c;
  double cost_done = 0.0;
  Progress progress("compression", ctx.show_progress);

  std::vector<Pose> poses;
  std::vector<CompressionResult> runs;
  std::string curves =
      "repeat,plate_displacement_mm,specimen_shortening_mm,diameter_change_um,force_N,kinetic_energy_J,work_J,"
      "kinetic_to_work\n";
  std::ostringstream table;
  table.precision(8);
  table << "repeat,seed,tilt_deg,roll_deg,initial_length_mm,youngs_modulus_Pa,youngs_modulus_specimen_Pa,"
           "youngs_modulus_secant_end_Pa,poisson_ratio,kinetic_to_work_fit_end,kinetic_to_work_end,peak_force_N,"
           "final_force_N,bonds,broken_bonds,steps,time_step_s,wall_s\n";
  LabResult r;
  std::vector<double> nu, e_specimen, e_secant, ke_fit, peaks, broken, exponents, secant_ratio;
  for (int k = 0; k < s.repeats; ++k) {
    const std::uint64_t seed = splitmix64(splitmix64(ctx.seed) + static_cast<std::uint64_t>(k));
    const Pose pose = draw_pose(s, seed);
    progress.update(cost_done / total_cost, "repeat " + std::to_string(k + 1) + " of " + std::to_string(s.repeats));
    const auto c = run_at(s, pose, s.plate_speed, s.displacement, ctx.threads);
    cost_done += costs[static_cast<std::size_t>(k)];
    const double ke = kinetic_ratio_at(window_end(c, fit_end));
    r.samples.push_back(c.youngs_modulus / f);
    nu.push_back(c.poisson_ratio);
    e_specimen.push_back(c.specimen_youngs_modulus / f);
    e_secant.push_back(c.youngs_modulus_secant / f);
    ke_fit.push_back(ke);
    peaks.push_back(c.peak_force / f);
    broken.push_back(static_cast<double>(c.broken_bonds));
    if (const double n = force_exponent(c); std::isfinite(n)) exponents.push_back(n);
    secant_ratio.push_back(c.youngs_modulus_secant / c.youngs_modulus);
    table << k + 1 << ',' << seed << ',' << pose.tilt / degree << ',' << pose.roll / degree << ','
          << 1e3 * c.initial_length << ',' << c.youngs_modulus / f << ',' << c.specimen_youngs_modulus / f << ','
          << c.youngs_modulus_secant / f << ',' << c.poisson_ratio << ',' << ke << ',' << c.kinetic_energy_ratio
          << ',' << c.peak_force / f << ',' << c.final_force / f << ',' << c.bonds << ',' << c.broken_bonds << ','
          << c.steps << ',' << c.time_step << ',' << c.wall_seconds << '\n';
    curves += curve_rows(std::to_string(k + 1), c, f);
    poses.push_back(pose);
    runs.push_back(c);
  }

  // The rate sweep, on the first repeat's specimen and pose, each run to the end of the fit window.
  nlohmann::json sweep = nlohmann::json::array();
  std::ostringstream sweep_csv;
  sweep_csv.precision(8);
  sweep_csv << "plate_speed_m_per_s,equivalent_speed_at_full_modulus_m_per_s,youngs_modulus_Pa,"
               "youngs_modulus_specimen_Pa,poisson_ratio,kinetic_to_work,steps,wall_s\n";
  std::string sweep_curves =
      "plate_speed_m_per_s,plate_displacement_mm,specimen_shortening_mm,diameter_change_um,force_N,"
      "kinetic_energy_J,work_J,kinetic_to_work\n";
  const Pose sweep_pose = poses.empty() ? Pose{} : poses.front();
  for (std::size_t j = 0; j < s.sweep_speeds.size(); ++j) {
    const double v = s.sweep_speeds[j];
    progress.update(cost_done / total_cost, "rate sweep " + std::to_string(j + 1) + " of " +
                                                std::to_string(s.sweep_speeds.size()));
    const auto c = run_at(s, sweep_pose, v, fit_end, ctx.threads);
    cost_done += costs[static_cast<std::size_t>(s.repeats) + j];
    const double ke = kinetic_ratio_at(c.curve.back());
    sweep.push_back({{"plate_speed", v},
                     {"equivalent_speed_at_full_modulus", v / std::sqrt(f)},
                     {"youngs_modulus", c.youngs_modulus / f},
                     {"youngs_modulus_specimen", c.specimen_youngs_modulus / f},
                     {"poisson_ratio", c.poisson_ratio},
                     {"kinetic_to_work", ke},
                     {"steps", c.steps},
                     {"wall_seconds", c.wall_seconds}});
    sweep_csv << v << ',' << v / std::sqrt(f) << ',' << c.youngs_modulus / f << ',' << c.specimen_youngs_modulus / f
              << ',' << c.poisson_ratio << ',' << ke << ',' << c.steps << ',' << c.wall_seconds << '\n';
    std::ostringstream speed;
    speed.precision(8);
    speed << v;
    sweep_curves += curve_rows(speed.str(), c, f);
  }
  progress.finish();

  ctx.write_artefact("compression_repeats.csv", table.str());
  ctx.write_artefact("compression_curves.csv", curves);
  if (!s.sweep_speeds.empty()) {
    ctx.write_artefact("rate_sweep.csv", sweep_csv.str());
    ctx.write_artefact("rate_sweep_curves.csv", sweep_curves);
  }

  const auto& t1 = paper::load_paper_data().table1;
  r.quantity = "Young's modulus of the stalk";
  r.symbol = "E";
  r.unit = "Pa";
  r.equation = "eq. (6): E = F l0 / (S dl), slope of F on the plate displacement over the fit window";
  r.input = t1.stalk_youngs_modulus;
  r.has_input = true;

  const auto& b = s.base;
  r.inputs = {
      {"specimen",
       {{"template", s.template_name},
        {"level", s.level},
        {"length", b.stalk.length},
        {"diameter", b.stalk.diameter},
        {"spheres", b.stalk.shape.radii.size()},
        {"mass", b.stalk.mass.mass},
        {"tilt_max_deg", s.tilt_max / degree}}},
      {"bond",
       {{"normal_stiffness", b.bond.normal_stiffness / f},
        {"shear_stiffness", b.bond.shear_stiffness / f},
        {"radius_multiplier", b.bond.radius_multiplier},
        {"critical_normal_stress", std::isfinite(b.bond.critical_normal_stress)
                                       ? nlohmann::json(b.bond.critical_normal_stress / f)
                                       : nlohmann::json("unbreakable")},
        {"critical_shear_stress", std::isfinite(b.bond.critical_shear_stress)
                                      ? nlohmann::json(b.bond.critical_shear_stress / f)
                                      : nlohmann::json("unbreakable")},
        {"damping_ratio", b.bond.damping_ratio},
        {"record_level", s.record.level},
        {"record_youngs_modulus_reached", s.record.youngs_modulus_reached}}},
      {"stalk", {{"density", b.stalk_material.density},
                 {"youngs_modulus", b.stalk_material.youngs_modulus / f},
                 {"poisson_ratio", b.stalk_material.poisson_ratio}}},
      {"steel", {{"density", b.plate_material.density},
                 {"youngs_modulus", b.plate_material.youngs_modulus / f},
                 {"poisson_ratio", b.plate_material.poisson_ratio}}},
      {"stalk_steel", {{"restitution", b.stalk_plate.restitution},
                       {"sliding_friction", b.stalk_plate.sliding_friction},
                       {"rolling_friction", b.stalk_plate.rolling_friction}}},
      {"youngs_modulus_factor", f},
      {"loading", {{"displacement", s.displacement},
                   {"plate_speed", s.plate_speed},
                   {"equivalent_speed_at_full_modulus", s.plate_speed / std::sqrt(f)},
                   {"paper_plate_speed", 5e-3 / 60.0},
                   {"paper_displacement", 4e-3},
                   {"time_step_fraction", b.time_step_fraction},
                   {"records", b.records}}},
      {"fit", {{"from_strain", s.fit_from_strain}, {"to_strain", s.fit_to_strain}}},
      {"repeats", s.repeats}};

  auto nu_summary = summary_of(nu);
  nu_summary["samples"] = nu;
  nu_summary["input"] = t1.stalk_poisson_ratio;
  if (nu_summary.contains("mean")) {
    nu_summary["difference"] = nu_summary["mean"].get<double>() - t1.stalk_poisson_ratio;
    nu_summary["relative_difference"] =
        (nu_summary["mean"].get<double>() - t1.stalk_poisson_ratio) / t1.stalk_poisson_ratio;
  }
  nu_summary["equation"] = "eq. (6): nu = dd l0 / (dl d0), slopes against the stalk's own shortening";
  r.details["poisson_ratio"] = nu_summary;
  r.details["youngs_modulus_specimen"] = summary_of(e_specimen);
  r.details["youngs_modulus_specimen"]["note"] =
      "eq. (6) with dl the stalk's own shortening (the end spheres' centres, what the paper's camera saw) instead of "
      "the plate displacement: without the Hertz compliance of the end spheres against the plates";
  r.details["youngs_modulus_secant_end"] = summary_of(e_secant);
  r.details["youngs_modulus_secant_end"]["note"] = "F l0 / (S dl) at the end of the loading, plate displacement";
  r.details["force_displacement_exponent"] = summary_of(exponents);
  r.details["force_displacement_exponent"]["note"] =
      "n of F = k dl^n: least-squares slope of ln F on ln dl over the upper half of each repeat's loading (1: linear "
      "through the origin, 1.5: Hertzian, > 1: stiffening toe)";
  r.details["secant_to_tangent_modulus"] = summary_of(secant_ratio);
  r.details["secant_to_tangent_modulus"]["note"] =
      "E secant at the end of the loading over E fitted on the window (eq. 6, plate displacement): 1 for a straight "
      "line through the origin, below 1 when the curve has a toe (seating), above 1 when it softens after the window";
  r.details["kinetic_to_work_at_fit_end"] = summary_of(ke_fit);
  r.details["peak_force"] = summary_of(peaks);
  r.details["broken_bonds"] = summary_of(broken);
  if (!runs.empty()) {
    r.details["bonds"] = runs.front().bonds;
    r.details["time_step"] = runs.front().time_step;
    r.details["rayleigh_time"] = runs.front().rayleigh_time;
    r.details["steps_per_repeat"] = runs.front().steps;
  }
  r.details["fit_rule"] =
      "least-squares slope of the plate force on the plate displacement over the strain window [from_strain, "
      "to_strain] of l0 (past the seating of the end spheres and of a tilted face, before any bond breaks)";
  r.details["what_varies"] =
      "each repeat's stalk axis is tilted from the plates' normal by an angle drawn uniformly over the solid angle "
      "of a cone of tilt_max_deg (end faces cut out of parallel) and rolled about its axis by a uniform angle; the "
      "sphere packing, bonds and materials are the same in every repeat";
  r.details["rate_sweep"] = sweep;
  if (s.sweep_speeds.size() >= 2) {
    const auto& slow = sweep[0];
    const auto& next = sweep[1];
    r.details["rate_sweep_plateau"] = {
        {"youngs_modulus_relative_change_two_slowest",
         (next["youngs_modulus"].get<double>() - slow["youngs_modulus"].get<double>()) /
             slow["youngs_modulus"].get<double>()},
        {"poisson_ratio_change_two_slowest",
         next["poisson_ratio"].is_number() && slow["poisson_ratio"].is_number()
             ? nlohmann::json(next["poisson_ratio"].get<double>() - slow["poisson_ratio"].get<double>())
             : nlohmann::json(nullptr)}};
  }
  r.details["similarity"] =
      "all stiffnesses and strengths times youngs_modulus_factor f give f times the forces of the unscaled model "
      "at sqrt(f) times the plate speed; E and forces are reported divided by f";

  // Force against plate displacement, every repeat.
  std::ostringstream gp;
  gp << "set datafile separator ','\n"
        "set title 'Plate compression of the bonded stalk (section 2.3.2): every repeat'\n"
        "set xlabel 'plate displacement dl [mm]'\nset ylabel 'force F [N]'\nset grid\nset key top left\n"
        "set arrow from "
     << 1e3 * s.fit_from_strain * length << ", graph 0 to " << 1e3 * s.fit_from_strain * length
     << ", graph 1 nohead dt 2\nset arrow from " << 1e3 * fit_end << ", graph 0 to " << 1e3 * fit_end
     << ", graph 1 nohead dt 2\n"
        "plot for [k=1:"
     << s.repeats << "] 'compression_curves.csv' using 2:($1==k ? $5 : 1/0) with lines notitle, "
     << "1/0 with lines dt 2 lc 'black' title 'fit window of eq. (6)'\n";
  ctx.plot("force_displacement.png", gp.str());
  if (!s.sweep_speeds.empty()) {
    std::ostringstream sp;
    sp << "set datafile separator ','\n"
          "set title 'Rate sweep: E by eq. (6) and kinetic energy / work at the end of the fit window'\n"
          "set xlabel 'plate speed [m/s] (paper: 5 mm/min = 8.3e-5 m/s)'\nset logscale x\n"
          "set ylabel 'E [Pa]'\nset y2label 'kinetic energy / work'\nset logscale y2\nset ytics nomirror\n"
          "set y2tics\nset grid\nset key top left\n"
          "plot 'rate_sweep.csv' using 1:3 with linespoints pt 7 lw 2 title 'E (plate displacement)', "
          "'' using 1:4 with linespoints pt 5 title 'E (stalk shortening)', "
          "'' using 1:6 axes x1y2 with linespoints pt 6 dt 2 title 'kinetic energy / work', "
       << r.input << " with lines dt 3 lc 'black' title 'Table 1: 4.34e9 Pa'\n";
    ctx.plot("rate_sweep.png", sp.str());
  }
  return r;
}

}  // namespace

const LabTestRegistration registration{"compression",
                                       "Young's modulus and Poisson's ratio by plate compression (2.3.2, eq. 6)",
                                       "lab/compression.toml", run};

}  // namespace calbench::lab::compression
