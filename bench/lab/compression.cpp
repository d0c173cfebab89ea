#include "bench/lab/compression.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "calibration/rsm/regression.hpp"
#include "data/embedded.hpp"
#include "dem/bond/bonded_body.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/simulation.hpp"

namespace calbench::lab {
namespace {

using dem::Vec3;

// Slope of y on x by least squares (the rsm regression engine, a line with intercept).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  Eigen::MatrixXd design(x.size(), 2);
  Eigen::VectorXd response(y.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    design(k, 0) = 1.0;
    design(k, 1) = x[k];
    response(k) = y[k];
  }
  return calibration::least_squares(design, response, {"Intercept", "dl"}).coefficients(1);
}

dem::walls::Wall plate(double height, double normal_z, int material) {
  dem::walls::Wall w;
  dem::walls::Plane p;
  p.point = Vec3(0, 0, height);
  p.normal = Vec3(0, 0, normal_z);
  w.shape = p;
  w.material = material;
  return w;
}

}  // namespace

CompressionResult run_compression(const CompressionTest& test) {
  if (!(test.strain > 0.0 && test.strain < 0.5))
    throw std::invalid_argument("compression: strain = " + std::to_string(test.strain) + ", expected in (0, 0.5)");
  if (!(test.loading_transits > 0.0) || !(test.time_step_fraction > 0.0) || test.records < 3)
    throw std::invalid_argument("compression: loading_transits and time_step_fraction must be positive and records >= 3");
  if (!(test.fit_from >= 0.0 && test.fit_from < test.fit_to && test.fit_to <= 1.0))
    throw std::invalid_argument("compression: expected 0 <= fit_from < fit_to <= 1");
  const auto start_clock = std::chrono::steady_clock::now();
  namespace dm = dem::material;
  dm::PairTable table;
  table.add_material(test.stalk_material);
  table.add_material(test.plate_material);
  // Stalk-stalk contacts only occur between pieces of broken bonds; they take the plate values.
  table.set_pair(test.stalk_material.name, test.stalk_material.name, test.stalk_plate);
  table.set_pair(test.stalk_material.name, test.plate_material.name, test.stalk_plate);
  table.set_pair(test.plate_material.name, test.plate_material.name, test.stalk_plate);
  dem::Simulation sim(std::move(table), dem::contact::ContactLaw{});
  sim.set_threads(test.threads);
  // A testing machine's loads dwarf the stalk's weight (0.5 g against hundreds of newtons).
  sim.set_gravity(Vec3::Zero());
  const auto& stalk = test.stalk;
  const auto body = dem::bond::add_bonded_stalk(sim, stalk, 0, test.bond, Vec3::Zero(), test.orientation);
  const auto& s = sim.spheres();
  const std::size_t first = body.first_sphere, count = body.sphere_count;

  // Space: where the plates go. Cylinder frame (the stalk's own, the rigid drift of its centroid
  // taken out): which spheres are the ends and the rim, and the rim's radial position.
  const dem::Quaternion to_cylinder = test.orientation.conjugate();
  auto centroid = [&] {
    Vec3 c = Vec3::Zero();
    for (std::size_t i = first; i < first + count; ++i) c += s.position[i];
    return Vec3(c / static_cast<double>(count));
  };
  const Vec3 centroid0 = centroid();
  std::vector<Vec3> local(count);
  auto to_local = [&] {
    const Vec3 drift = centroid() - centroid0;
    for (std::size_t i = first; i < first + count; ++i)
      local[i - first] = to_cylinder * (s.position[i] - drift) + stalk.mass.centre;
  };
  to_local();
  double bottom = INFINITY, top = -INFINITY, rim = 0.0, foot = INFINITY, head = -INFINITY;
  for (std::size_t i = first; i < first + count; ++i) {
    bottom = std::min(bottom, s.position[i].z() - s.radius[i]);
    top = std::max(top, s.position[i].z() + s.radius[i]);
    foot = std::min(foot, local[i - first].z() - s.radius[i]);
    head = std::max(head, local[i - first].z() + s.radius[i]);
  }
  const double l0 = top - bottom, d0 = stalk.diameter, area = M_PI * d0 * d0 / 4.0;
  const double own_length = head - foot, middle = 0.5 * (head + foot);
  // The spheres that touch each end face, and the outermost ones of the middle half.
  std::vector<std::size_t> lower, upper, outer;
  const double touch = 1e-9 * own_length;
  for (std::size_t i = first; i < first + count; ++i) {
    const Vec3& p = local[i - first];
    if (p.z() - s.radius[i] <= foot + touch) lower.push_back(i);
    if (p.z() + s.radius[i] >= head - touch) upper.push_back(i);
    if (std::abs(p.z() - middle) <= 0.25 * own_length) rim = std::max(rim, std::hypot(p.x(), p.y()));
  }
  for (std::size_t i = first; i < first + count; ++i) {
    const Vec3& p = local[i - first];
    if (rim > 1e-3 * d0 && std::abs(p.z() - middle) <= 0.25 * own_length && std::hypot(p.x(), p.y()) >= rim - 1e-9 * d0)
      outer.push_back(i);
  }
  // The gauge is measured along the plates' normal, as the camera beside the machine sees it.
  auto mean_z = [&](const std::vector<std::size_t>& set) {
    double z = 0.0;
    for (auto i : set) z += s.position[i].z();
    return z / static_cast<double>(set.size());
  };
  auto mean_radius = [&] {
    double r = 0.0;
    for (auto i : outer) r += std::hypot(local[i - first].x(), local[i - first].y());
    return outer.empty() ? NAN : r / static_cast<double>(outer.size());
  };
  const double gauge0 = mean_z(upper) - mean_z(lower), radius0 = mean_radius();

  sim.add_wall(plate(bottom, 1.0, 1));
  const std::size_t upper_plate = sim.add_wall(plate(top, -1.0, 1));

  const double rayleigh = sim.rayleigh_time() * std::sqrt(body.mass_scale);  // the spheres' true density
  const double dt = std::min(test.time_step_fraction * sim.bonds().stable_time_step(s), 0.2 * rayleigh);
  sim.set_time_step(dt);
  const double wave_speed = std::sqrt(test.stalk_material.youngs_modulus / test.stalk_material.density);
  const double loading_time = test.loading_transits * l0 / wave_speed;
  const double travel = test.strain * l0;
  sim.walls()[upper_plate].motion.velocity = Vec3(0, 0, -travel / loading_time);
  const auto steps = static_cast<std::size_t>(std::ceil(loading_time / dt));
  const std::size_t chunk = std::max<std::size_t>(1, steps / test.records);

  CompressionResult r{};
  r.time_step = dt;
  r.rayleigh_time = rayleigh;
  r.bonds = sim.bonds().size();
  r.initial_length = l0;
  r.gauge_length = gauge0;
  double work = 0.0, last_displacement = 0.0, last_force = 0.0;
  std::size_t done = 0;
  while (done < steps) {
    const std::size_t n = std::min(chunk, steps - done);
    sim.run(n);
    done += n;
    const double displacement = -sim.walls()[upper_plate].translation.z();
    const double force = 0.5 * (sim.wall_force(upper_plate).z() - sim.wall_force(0).z());
    work += 0.5 * (force + last_force) * (displacement - last_displacement);
    last_displacement = displacement;
    last_force = force;
    to_local();
    r.curve.push_back({displacement, gauge0 - (mean_z(upper) - mean_z(lower)), 2.0 * (mean_radius() - radius0), force,
                       sim.kinetic_energy(), work});
    r.peak_force = std::max(r.peak_force, force);
  }
  r.steps = done;
  r.final_force = last_force;
  r.broken_bonds = sim.broken_bond_count();
  double kinetic = sim.kinetic_energy();
  r.kinetic_energy_ratio = work > 0.0 ? kinetic / work : NAN;

  std::vector<double> plate_dl, specimen_dl, diameter, force;
  for (const auto& p : r.curve)
    if (p.plate_displacement >= test.fit_from * travel && p.plate_displacement <= test.fit_to * travel * (1.0 + 1e-12)) {
      plate_dl.push_back(p.plate_displacement);
      specimen_dl.push_back(p.specimen_shortening);
      diameter.push_back(p.diameter_change);
      force.push_back(p.force);
    }
  if (plate_dl.size() < 3) throw std::invalid_argument("compression: fewer than 3 records in the fit window; raise records");
  r.youngs_modulus = slope(plate_dl, force) * l0 / area;
  r.youngs_modulus_secant = last_force * l0 / (area * last_displacement);
  // The specimen's strain is over its gauge (the distance of the end spheres' centres).
  r.specimen_youngs_modulus = slope(specimen_dl, force) * gauge0 / area;
  r.poisson_ratio = outer.empty() ? NAN : slope(specimen_dl, diameter) * gauge0 / d0;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_clock).count();
  return r;
}

StiffnessCalibration calibrate_bond_stiffness(const CompressionTest& base, double target,
                                              const std::vector<double>& normal_stiffnesses, double shear_ratio) {
  if (normal_stiffnesses.size() < 2)
    throw std::invalid_argument("bond stiffness calibration: expected at least 2 normal stiffnesses, got " +
                                std::to_string(normal_stiffnesses.size()));
  StiffnessCalibration c;
  c.target = target;
  c.shear_ratio = shear_ratio;
  c.normal_stiffness = normal_stiffnesses;
  auto run_at = [&](double kn) {
    CompressionTest t = base;
    t.bond.normal_stiffness = kn;
    t.bond.shear_stiffness = shear_ratio * kn;
    return run_compression(t);
  };
  for (double kn : normal_stiffnesses) c.runs.push_back(run_at(kn));

  const int n = static_cast<int>(normal_stiffnesses.size());
  auto solve = [&](bool specimen_based) {
    StiffnessSolution solution;
    Eigen::MatrixXd x(n, 1);
    Eigen::VectorXd y(n);
    for (int k = 0; k < n; ++k) {
      x(k, 0) = std::log10(normal_stiffnesses[k]);
      y(k) = std::log10(specimen_based ? c.runs[k].specimen_youngs_modulus : c.runs[k].youngs_modulus);
    }
    auto& fit = solution.fit;
    fit.factor_names = {"log10_kn"};
    fit.terms = calibration::standard_terms(1, n >= 3 ? calibration::ModelOrder::quadratic
                                                     : calibration::ModelOrder::linear);
    std::vector<std::string> names;
    for (const auto& t : fit.terms) names.push_back(calibration::term_name(t, fit.factor_names));
    fit.coefficients = calibration::least_squares(calibration::model_matrix(fit.terms, x), y, names).coefficients;
    // Solve fit(x) = log10 target by bisection over the tried range: a sign change is required,
    // so an extrapolation is refused.
    double lo = x.minCoeff(), hi = x.maxCoeff();
    const double goal = std::log10(target);
    auto residual = [&](double v) { return fit.predict(Eigen::VectorXd::Constant(1, v)) - goal; };
    double f_lo = residual(lo);
    const double f_hi = residual(hi);
    if (f_lo * f_hi > 0.0) {
      std::ostringstream m;
      m << "bond stiffness calibration (" << (specimen_based ? "specimen" : "plate") << "): the target E = " << target
        << " Pa lies outside what the tried k_n from " << std::pow(10.0, lo) << " to " << std::pow(10.0, hi)
        << " Pa/m give (" << std::pow(10.0, f_lo + goal) << " to " << std::pow(10.0, f_hi + goal) << " Pa)";
      solution.why_not = m.str();
      return solution;
    }
    for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
      const double mid = 0.5 * (lo + hi), f_mid = residual(mid);
      if ((f_mid < 0.0) == (f_lo < 0.0)) lo = mid, f_lo = f_mid;
      else hi = mid;
    }
    solution.found = true;
    solution.normal_stiffness = std::pow(10.0, 0.5 * (lo + hi));
    solution.check = run_at(solution.normal_stiffness);
    return solution;
  };
  c.plate = solve(false);
  c.specimen = solve(true);
  if (!c.plate.found && !c.specimen.found)
    throw std::invalid_argument(c.plate.why_not + "; " + c.specimen.why_not + "; widen the range");
  return c;
}

BondRecord load_bond_record(const std::string& path_or_embedded) {
  std::string text, source = path_or_embedded;
  if (std::filesystem::exists(path_or_embedded)) {
    std::ifstream in(path_or_embedded);
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
  } else if (const auto embedded = data::embedded_file(path_or_embedded)) {
    text = std::string(*embedded);
    source = "embedded:" + path_or_embedded;
  } else {
    throw std::invalid_argument("bond record '" + path_or_embedded + "': no such file (nor an embedded one)");
  }
  const auto document = config::Document::parse(text, source);
  const auto root = document.root();
  const auto table = root.optional_table("bond");
  if (!table) throw std::invalid_argument(source + ": expected a [bond] table (the bonded form's bond)");
  BondRecord r;
  auto& b = r.bond;
  const auto& specs = dem::bond::BondParameters::parameters;
  auto read = [&](std::size_t k, double& value) {
    const auto& spec = specs[k];
    value = table->number_in(std::string(spec.name), spec.minimum, spec.maximum, spec.default_value);
  };
  read(0, b.normal_stiffness);
  read(1, b.shear_stiffness);
  read(2, b.radius_multiplier);
  read(3, b.critical_normal_stress);
  read(4, b.critical_shear_stress);
  read(5, b.damping_ratio);
  r.level = table->string("level", "");
  r.youngs_modulus_reached = table->number("youngs_modulus_reached", NAN);
  r.youngs_modulus_specimen = table->number("youngs_modulus_specimen", NAN);
  r.poisson_ratio_measured = table->number("poisson_ratio_measured", NAN);
  r.time_step = table->number("time_step", NAN);
  r.compression_steps = table->integer("compression_steps", 0);
  r.method = table->string("method", "");
  table->finish();
  return r;
}

}  // namespace calbench::lab
