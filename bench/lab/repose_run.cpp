// `calbench run repose`: the cylinder-lifting test of section 2.4 [Liu et al., cotton stalk DEM
// calibration, open access], the simulation in repose.cpp, the photographs and the result here.
#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/repose.hpp"
#include "bench/lab/size_delivery.hpp"
#include "bench/paper/paper_data.hpp"
#include "imaging/repose_image.hpp"

namespace calbench::lab {
namespace {

nlohmann::json side_json(const imaging::SideFit& s) {
  return {{"angle_deg", s.angle_deg}, {"r2", s.line.r_squared}, {"points", s.line.points},
          {"rms_residual", s.line.rms_residual}};
}

nlohmann::json pair_json(const dem::material::PairParameters& p) {
  return {{"restitution", p.restitution}, {"static_friction", p.sliding_friction}, {"rolling_friction", p.rolling_friction}};
}

double mean_of(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }

nlohmann::json summary_with_note(const std::vector<double>& samples, const std::string& note) {
  nlohmann::json j = summarise(samples);
  j["samples"] = samples;
  j["note"] = note;
  return j;
}

// The overrides that decide the simulation: all but those of [views] and [measurement].
std::vector<std::string> simulation_sets(const std::vector<std::string>& sets) {
  std::vector<std::string> out;
  for (const auto& s : sets)
    if (s.rfind("views.", 0) != 0 && s.rfind("measurement.", 0) != 0) out.push_back(s);
  return out;
}

// The result.json of the run measurement.piles_from names, after checking that it simulated what
// this config asks for: a pile from another simulation would be measured as if it were this one's.
nlohmann::json piles_source(const repose::Setup& setup, const RunContext& ctx) {
  namespace fs = std::filesystem;
  const std::string key = setup.piles_from_where + ": key 'measurement.piles_from'";
  const fs::path file = fs::path(setup.piles_from) / "result.json";
  if (!fs::exists(file))
    throw std::invalid_argument(key + ": expected the folder of an earlier repose run, but " + file.string() +
                                " does not exist");
  nlohmann::json r;
  try {
    r = nlohmann::json::parse(io::read_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(key + ": " + file.string() + " is not JSON: " + e.what());
  }
  auto differs = [&](const std::string& what, const nlohmann::json& theirs, const nlohmann::json& ours) {
    throw std::invalid_argument(key + ": " + file.string() + " simulated another pile: its " + what + ": " +
                                theirs.dump() + ", this run's: " + ours.dump() +
                                " (only [views] and [measurement] may differ)");
  };
  if (r.value("test", "") != "repose") differs("test", r.value("test", nlohmann::json()), "repose");
  if (r.value("seed", nlohmann::json()) != nlohmann::json(ctx.seed)) differs("seed", r.value("seed", nlohmann::json()), ctx.seed);
  if (r.value("quick", nlohmann::json()) != nlohmann::json(ctx.quick))
    differs("quick", r.value("quick", nlohmann::json()), ctx.quick);
  if (r.value("config_sources", nlohmann::json()) != nlohmann::json(ctx.config_sources))
    differs("config_sources", r.value("config_sources", nlohmann::json()), ctx.config_sources);
  const auto theirs = simulation_sets(r.value("sets", std::vector<std::string>{}));
  if (theirs != simulation_sets(ctx.sets)) differs("--set overrides outside [views] and [measurement]", theirs, simulation_sets(ctx.sets));
  const auto repeats = r.value("details", nlohmann::json::object()).value("repeats", nlohmann::json::array());
  if (!repeats.is_array() || static_cast<int>(repeats.size()) != setup.repeats)
    differs("number of repeats", repeats.is_array() ? repeats.size() : 0, setup.repeats);
  return r;
}

LabResult run(const config::Table& config, RunContext& ctx) {
  const repose::Setup setup = repose::read_setup(config);
  ctx.config_read();
  const nlohmann::json source = setup.piles_from.empty() ? nlohmann::json() : piles_source(setup, ctx);
  const auto paper = paper::load_paper_data();

  LabResult result;
  result.quantity = "angle of repose";
  result.symbol = "theta";
  result.unit = "deg";
  result.equation = "section 2.4.1: tan(theta) = slope of the least-squares boundary line; mean of the +X and +Y views";
  result.inputs = {
      {"stalk_stalk", pair_json(setup.stalk_stalk)},
      {"stalk_steel", pair_json(setup.stalk_steel)},
      {"rolling_model", setup.rolling_model},
      {"clump_mass", clump_mass_name(setup.clump_mass)},
      {"rolling_arm_factor", setup.rolling_arm_factor},
      {"cohesion", setup.cohesion},
      {"stalk_stalk_surface_energy", setup.stalk_stalk.surface_energy},
      {"stalk_steel_surface_energy", setup.stalk_steel.surface_energy},
      {"size_min_factor", setup.stalk_template.size_law.min_factor},
      {"size_max_factor", setup.stalk_template.size_law.max_factor},
      {"view_tilt_deg", setup.view_tilt_deg},
      {"threshold", setup.threshold.to_string()},
      {"level", setup.level},
      {"count", setup.count},
      {"stalk_youngs_modulus", setup.stalk.youngs_modulus},
      {"stalk_youngs_modulus_table1", setup.table1_stalk_youngs_modulus},
      {"stalk_density", setup.stalk.density},
      {"stalk_poisson_ratio", setup.stalk.poisson_ratio},
      {"steel", {{"density", setup.steel.density}, {"youngs_modulus", setup.steel.youngs_modulus},
                 {"poisson_ratio", setup.steel.poisson_ratio}}},
      {"cylinder_diameter", setup.cylinder_diameter},
      {"cylinder_height", setup.cylinder_height},
      {"lift_speed", setup.lift_speed},
      {"chassis", setup.chassis},
      {"chassis_diameter", setup.chassis_diameter},
      {"time_step_fraction", setup.time_step_fraction},
      {"settle_time", setup.settle_time},
      {"total_time", setup.total_time},
      {"rest_speed", setup.rest_speed},
      {"rest_ends_phases", setup.rest_ends_phases},
      {"repeats", setup.repeats},
      {"piles_from", setup.piles_from}};

  // The level camera's calibration: an orthographic view's pixels are square, field_width wide.
  const double metres_per_px = setup.field_width / setup.width_px;

  nlohmann::json repeats = nlohmann::json::array();
  std::vector<double> all_geometric, height_samples, radius_samples, all_diameter_factors;
  for (int k = 0; k < setup.repeats; ++k) {
    const std::uint64_t seed = ctx.seed + 7919ULL * static_cast<std::uint64_t>(k);
    const std::string suffix = setup.repeats > 1 ? "_r" + std::to_string(k + 1) : "";
    Progress bar("repose" + (setup.repeats > 1 ? " " + std::to_string(k + 1) + "/" + std::to_string(setup.repeats) : ""),
                 ctx.show_progress);
    const auto outcome =
        source.is_null()
            ? repose::simulate(setup, seed, ctx.threads, [&](double f, const std::string& d) { bar.update(f, d); })
            : repose::load_outcome(setup.piles_from, suffix, source["details"]["repeats"][static_cast<std::size_t>(k)]);
    bar.finish();

    std::ostringstream series;
    series << "time_s,phase,stalks,kinetic_energy_J,rms_speed_m_per_s,lift_m\n";
    for (const auto& s : outcome.series)
      series << s.time << ',' << s.phase << ',' << s.stalks << ',' << s.kinetic_energy << ',' << s.rms_speed << ','
             << s.lift << '\n';
    ctx.write_artefact("series" + suffix + ".csv", series.str());
    if (k == 0)
      ctx.plot("series.png",
               "set datafile separator ','\nset key top right\nset xlabel 'time [s]'\nset ylabel 'rms speed [m/s]'\n"
               "set logscale y\nset y2label 'cylinder lift [mm]'\nset y2tics\nset ytics nomirror\n"
               "set title 'Repose test: stalks'' rms speed and the cylinder lift'\n"
               "plot 'series" + suffix + ".csv' using 1:5 skip 1 with lines lw 2 title 'rms speed sqrt(2 KE / M)', "
               "'' using 1:($6*1000) skip 1 axes x1y2 with lines lw 2 dt 2 title 'lift'");

    ctx.write_artefact("spheres" + suffix + ".csv", repose::spheres_csv(outcome.spheres, outcome.chassis_top));
    // What the factory delivered against the declared size law (2.2.2), per repeat and pooled.
    nlohmann::json delivered = nullptr;
    if (!outcome.diameter_factors.empty()) {
      std::ostringstream sizes_csv;
      sizes_csv << std::setprecision(17) << "diameter_factor,length_factor\n";
      for (std::size_t i = 0; i < outcome.diameter_factors.size(); ++i)
        sizes_csv << outcome.diameter_factors[i] << ',' << outcome.length_factors[i] << '\n';
      ctx.write_artefact("stalk_sizes" + suffix + ".csv", sizes_csv.str());
      const auto& law = setup.stalk_template.size_law;
      const auto d = size_delivery(outcome.diameter_factors, law.min_factor, law.max_factor);
      // One repeat: its histogram is the pooled one written below.
      if (!suffix.empty()) ctx.write_artefact("size_histogram" + suffix + ".csv", size_delivery_csv(d));
      delivered = {{"diameter_factor", size_delivery_json(d, "size_histogram" + (suffix.empty() ? "" : suffix) + ".csv")}};
      if (law.independent)
        delivered["length_factor"] = size_delivery_json(size_delivery(outcome.length_factors, law.min_factor, law.max_factor));
      all_diameter_factors.insert(all_diameter_factors.end(), outcome.diameter_factors.begin(),
                                  outcome.diameter_factors.end());
    }
    if (std::all_of(outcome.spheres.begin(), outcome.spheres.end(), [](const repose::PileSphere& s) { return s.chassis; }))
      throw std::runtime_error("repose: no stalk is left on the chassis (all fell off or none was made)");

    // Each view's picture is saved before the pipeline measures it, so that one it cannot measure
    // can be looked at; its stages after.
    repose::PileObserver observer;
    observer.rendered = [&](const std::string& direction, const cv::Mat& image) {
      std::vector<unsigned char> png;
      cv::imencode(".png", image, png);
      ctx.write_artefact(repose::view_stem(direction) + suffix + ".png", std::string(png.begin(), png.end()));
    };
    observer.measured = [&](const repose::ViewMeasurement& view) {
      if (view.has_stages)
        for (const auto& path : imaging::write_stages(view.stages, ctx.out, repose::view_stem(view.direction) + suffix))
          ctx.artefacts.push_back(path.filename().string());
    };
    repose::PileMeasurement measured;
    try {
      measured = repose::measure_pile(outcome.spheres, outcome.chassis_top, setup, k == 0, observer);
    } catch (const repose::ViewUnmeasurable& e) {
      throw std::runtime_error(std::string("repose: the image pipeline could not measure view ") + e.direction + " (" +
                               repose::view_stem(e.direction) + suffix + ".png): " + e.reason);
    }

    nlohmann::json views = nlohmann::json::array();
    std::vector<double> view_angles, view_heights, view_radii;
    for (const auto& view : measured.views) {
      nlohmann::json silhouette;
      if (view.silhouette)
        silhouette = {{"angle_deg", view.silhouette->angle_deg()},
                      {"left", side_json(view.silhouette->left)},
                      {"right", side_json(view.silhouette->right)},
                      {"height_m", view.silhouette->height}};
      else
        silhouette = {{"angle_deg", nullptr}, {"error", view.silhouette_error}};
      view_angles.push_back(view.measured.angle_deg());
      view_heights.push_back(view.geometry.pile_height);
      view_radii.push_back(view.geometry.base_radius);
      views.push_back({{"direction", view.direction},
                       {"image", repose::view_stem(view.direction) + suffix + ".png"},
                       {"angle_deg", view.measured.angle_deg()},
                       {"left", side_json(view.measured.left)},
                       {"right", side_json(view.measured.right)},
                       {"pile_height_px", view.measured.height_px},
                       {"pile_height_m", view.geometry.pile_height},
                       {"base_radius_m", view.geometry.base_radius},
                       {"metres_per_px", metres_per_px},
                       {"base_strip", view.measured.base_strip},
                       {"silhouette_from_positions", silhouette}});
    }
    const double views_mean = measured.angle_deg;
    if (setup.repeats == 1) {
      result.samples = view_angles;
      height_samples = view_heights;
      radius_samples = view_radii;
    } else {
      result.samples.push_back(views_mean);
      height_samples.push_back(measured.pile_height);
      radius_samples.push_back(measured.base_radius);
    }
    ctx.write_artefact("profile" + suffix + ".csv", repose::profile_csv(measured.profile));

    nlohmann::json geometric_json;
    nlohmann::json positions_profile = nullptr;
    if (measured.geometric) {
      const auto& geometric = *measured.geometric;
      all_geometric.push_back(geometric.angle_deg);
      positions_profile = "profile_positions" + suffix + ".csv";
      ctx.write_artefact(positions_profile.get<std::string>(),
                         repose::profile_csv({geometric.profile_radius, geometric.profile_height, geometric.profile_sd}));
      nlohmann::json sectors = nlohmann::json::array();
      for (const auto& p : geometric.pairs)
        sectors.push_back({{"azimuth_deg", p.azimuth_deg},
                           {"left", side_json(p.fit.left)},
                           {"right", side_json(p.fit.right)},
                           {"height_m", p.fit.height}});
      geometric_json = {{"angle_deg", geometric.angle_deg}, {"sd_deg", geometric.sd_deg}, {"sector_pairs", sectors}};
    } else {
      geometric_json = {{"angle_deg", nullptr}, {"error", measured.geometric_error}};
    }
    const nlohmann::json difference =
        geometric_json["angle_deg"].is_null() ? nlohmann::json(nullptr)
                                              : nlohmann::json(views_mean - geometric_json["angle_deg"].get<double>());
    repeats.push_back(
        {{"seed", seed},
         {"views", views},
         {"angle_deg", views_mean},
         {"pile_height_m", measured.pile_height},
         {"base_radius_m", measured.base_radius},
         {"profile_csv", "profile" + suffix + ".csv"},
         {"profile_positions_csv", positions_profile},
         {"geometric", geometric_json},
         {"image_minus_geometric_deg", difference},
         {"stalks_requested", setup.count},
         {"stalks_inserted", outcome.stalks_inserted},
         {"stalks_removed", outcome.stalks_removed},
         {"size_delivered", delivered},
         {"stalks_in_pile", outcome.series.empty() ? 0 : outcome.series.back().stalks},
         {"pile_spheres", outcome.pile_spheres},
         {"spheres_per_stalk", outcome.spheres_per_stalk_max},
         {"buried_per_stalk", outcome.buried_per_stalk},
         {"chassis_stalks", outcome.chassis_stalks},
         {"chassis_spheres", outcome.chassis_spheres},
         {"chassis_coverage", outcome.chassis_coverage},
         {"chassis_top_m", outcome.chassis_top},
         {"time_step_s", outcome.time_step},
         {"rayleigh_time_s", outcome.rayleigh_time},
         {"settle_end_s", outcome.settle_end},
         {"cylinder_cleared_s", outcome.cleared_time},
         {"end_s", outcome.end_time},
         {"lift_duration_s", outcome.end_time - outcome.settle_end},
         {"at_rest", outcome.at_rest},
         {"final_rms_speed_m_per_s", outcome.final_rms_speed},
         {"steps", outcome.steps},
         {"neighbour_list_builds", outcome.neighbour_list_builds},
         {"simulation_wall_seconds", outcome.wall_seconds},
         {"piles_from", setup.piles_from.empty() ? nlohmann::json(nullptr) : nlohmann::json(setup.piles_from)}});
  }

  nlohmann::json pooled_sizes = nullptr;
  if (!all_diameter_factors.empty()) {
    const auto& law = setup.stalk_template.size_law;
    const auto d = size_delivery(all_diameter_factors, law.min_factor, law.max_factor);
    ctx.write_artefact("size_histogram.csv", size_delivery_csv(d));
    pooled_sizes = size_delivery_json(d, "size_histogram.csv");
    pooled_sizes["delivery"] = setup.size_delivery;
    pooled_sizes["note"] = "diameter factors of every stalk the factory inserted, all repeats, against the declared "
                           "uniform law (section 2.2.2); ks_distance: Kolmogorov-Smirnov sup |F_n - F|";
  }
  result.details = {
      {"repeats", repeats},
      {"size_delivered", pooled_sizes},
      {"geometric_angle_deg", all_geometric.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean_of(all_geometric))},
      {"pile_height", summary_with_note(height_samples,
                                        "[m] apex above the base line in the images (pixels x field_width / width_px); "
                                        "samples as the angle's")},
      {"base_radius", summary_with_note(radius_samples,
                                        "[m] half the distance between where the two fitted boundary lines meet the "
                                        "base line, in the images; samples as the angle's")},
      {"profile_note",
       "profile_csv (radius_m,height_m,sd_m): the images' silhouettes, height above the base line against the distance "
       "from the base's centre (midway between the fitted toes), in bins of measurement.bin_width; mean and sd over "
       "both sides of every view, bins all of them reach. profile_positions_csv: the same from particle positions, "
       "the outer surface of the azimuthal sectors around the pile's centroid, mean and sd over the sectors"},
      {"note", "angle_deg samples: the image angle of each view (one repeat) or the mean of the views per repeat; "
               "geometric: outer surface per azimuthal sector from particle positions, same apex and toe rule"},
      {"paper",
       {{"physical", {{"mean_deg", paper.repose_angle.mean}, {"sd_deg", paper.repose_angle.sd},
                      {"n", paper.repose_angle.n}, {"section", paper.repose_angle.section}}},
        {"edem_verification_deg", paper.verification_deg},
        {"edem_verification_mean_deg", paper.verification_mean_deg},
        {"note", "reported beside the result, never used to tune it (data/cotton_stalk/measurements.toml, "
                 "verification.csv; Liu et al., sections 2.4.1 and 3.2)"}}}};
  return result;
}

}  // namespace

const LabTestRegistration registration{"repose", "Angle of repose by cylinder lifting, +X and +Y views (2.4)",
                                       "lab/repose.toml", run};

}  // namespace calbench::lab
