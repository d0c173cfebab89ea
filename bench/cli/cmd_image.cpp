// `calbench image PHOTO...`: the angle of repose of each photographed (or rendered) pile, by the
// imaging pipeline of imaging/repose_image.hpp (the paper's section 2.4.1, Figure 6). With --json:
//
//   {"images": [{"file": ..., "left_deg": ..., "right_deg": ..., "angle_deg": ..., "left_r2": ...,
//                "right_r2": ..., ...more keys}], "mean_angle_deg": ..., "sd_angle_deg": ...}
//
// angle_deg is the mean of the two one-sided angles. Every file is measured before anything is
// printed, so a bad file (named in the message, exit status 2) leaves no partial report.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "imaging/repose_image.hpp"

namespace calbench::cli {
namespace {

namespace im = calbench::imaging;

struct ImageArgs {
  std::vector<std::string> photos;
  std::string roi, debug_dir, threshold = "otsu", polarity = "auto", illumination = "polynomial";
  im::ReposeImageOptions options;
  bool json = false;
};

std::string dashed(std::string_view name) {
  std::string s(name);
  for (auto& c : s)
    if (c == '_') c = '-';
  return "--" + s;
}

std::string fixed(double value, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string short_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

void add_numeric(CLI::App* cmd, const im::ParameterSpec& spec, double& target) {
  target = spec.default_value;
  cmd->add_option(dashed(spec.name), target,
                  std::string(spec.doc) + " [" + std::string(spec.unit) + ", default " + short_number(spec.default_value) +
                      ", range " + short_number(spec.minimum) + " to " + short_number(spec.maximum) + "]");
}

nlohmann::ordered_json to_json(const std::string& file, const im::ReposeImageResult& r) {
  nlohmann::ordered_json j;
  j["file"] = file;
  j["left_deg"] = r.left.angle_deg;
  j["right_deg"] = r.right.angle_deg;
  j["angle_deg"] = r.angle_deg();
  j["left_r2"] = r.left.line.r_squared;
  j["right_r2"] = r.right.line.r_squared;
  j["left_rms_residual_px"] = r.left.line.rms_residual;
  j["right_rms_residual_px"] = r.right.line.rms_residual;
  j["left_points"] = r.left.line.points;
  j["right_points"] = r.right.line.points;
  j["apex_x_px"] = r.apex_x_px;
  j["apex_y_px"] = r.apex_y_px;
  j["base_y_px"] = r.base_y_px;
  j["pile_height_px"] = r.height_px;
  j["base_strip"] = r.base_strip;
  j["polarity"] = std::string(im::to_string(r.polarity));
  j["threshold_gray"] = r.threshold_gray;
  j["working_scale"] = r.working_scale;
  j["image_width_px"] = r.image_size.width;
  j["image_height_px"] = r.image_size.height;
  return j;
}

void add(CLI::App& root) {
  static ImageArgs args;
  auto* cmd = root.add_subcommand(
      "image", "Measure the angle of repose of piles in photographs or rendered views (paper section 2.4.1)");
  cmd->add_option("PHOTO", args.photos, "Image files (PNG, JPEG, TIFF, ...), one pile each, base line horizontal")
      ->required();
  cmd->add_option("--roi", args.roi, "Region of interest x,y,w,h in pixels of each image (default: whole image)");
  cmd->add_option("--debug-dir", args.debug_dir,
                  "Write the stage images (a_preprocessed ... f_fit, paper Figure 6 a-f) of each image into DIR");
  cmd->add_option("--threshold", args.threshold, "otsu | adaptive | a gray level 0-255 (default otsu)");
  cmd->add_option("--polarity", args.polarity, "dark (pile darker than background) | light | auto (default auto)");
  cmd->add_option("--illumination", args.illumination, "Uneven-lighting correction: polynomial | off (default polynomial)");
  add_numeric(cmd, im::toe_fraction_spec, args.options.band.toe_fraction);
  add_numeric(cmd, im::apex_fraction_spec, args.options.band.apex_fraction);
  add_numeric(cmd, im::working_max_spec, args.options.working_max_px);
  add_numeric(cmd, im::denoise_sigma_spec, args.options.denoise_sigma_px);
  add_numeric(cmd, im::open_radius_spec, args.options.open_radius_px);
  add_numeric(cmd, im::min_area_spec, args.options.min_area_fraction);
  add_numeric(cmd, im::adaptive_contrast_spec, args.options.adaptive_contrast_gray);
  cmd->add_flag("--json", args.json, "Write JSON instead of the report");
  cmd->callback([] {
    auto options = args.options;
    options.threshold = im::Threshold::parse(args.threshold, "--threshold");
    options.polarity = im::parse_polarity(args.polarity, "--polarity");
    options.illumination = im::parse_illumination(args.illumination, "--illumination");
    if (!args.roi.empty()) options.roi = im::parse_roi(args.roi, "--roi");
    options.validate("calbench image");

    std::vector<im::ReposeImageResult> results;
    std::map<std::string, int> stems;
    for (const auto& photo : args.photos) {
      im::ReposeImageStages stages;
      im::ReposeImageStages* keep = args.debug_dir.empty() ? nullptr : &stages;
      std::string stem = std::filesystem::path(photo).stem().string();
      if (const int seen = stems[stem]++; seen > 0) stem += "_" + std::to_string(seen + 1);
      try {
        results.push_back(im::measure_repose_image_file(photo, options, keep));
      } catch (const std::invalid_argument& e) {
        if (!keep || stages.named().empty()) throw;
        im::write_stages(stages, args.debug_dir, stem);
        throw InputError(std::string(e.what()) + " (the stages so far are in " + args.debug_dir + ")");
      }
      if (keep) im::write_stages(stages, args.debug_dir, stem);
    }

    double mean = 0.0, sd = 0.0;
    for (const auto& r : results) mean += r.angle_deg();
    mean /= static_cast<double>(results.size());
    for (const auto& r : results) sd += (r.angle_deg() - mean) * (r.angle_deg() - mean);
    sd = results.size() > 1 ? std::sqrt(sd / static_cast<double>(results.size() - 1)) : 0.0;

    if (args.json) {
      nlohmann::ordered_json j;
      j["images"] = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < results.size(); ++i) j["images"].push_back(to_json(args.photos[i], results[i]));
      j["mean_angle_deg"] = mean;
      j["sd_angle_deg"] = sd;
      std::cout << j.dump(2) << '\n';
      return;
    }
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      std::cout << args.photos[i] << ": angle of repose " << fixed(r.angle_deg(), 2) << " deg (left "
                << fixed(r.left.angle_deg, 2) << ", right " << fixed(r.right.angle_deg, 2) << ")\n"
                << "  fit R^2 left " << fixed(r.left.line.r_squared, 4) << ", right " << fixed(r.right.line.r_squared, 4)
                << "; rms residual " << fixed(r.left.line.rms_residual, 1) << " / "
                << fixed(r.right.line.rms_residual, 1) << " px; " << r.left.line.points << " / "
                << r.right.line.points << " boundary points\n"
                << "  pile height " << fixed(r.height_px, 0) << " px, base line y = " << fixed(r.base_y_px, 0)
                << " px, polarity " << im::to_string(r.polarity) << ", gray threshold " << fixed(r.threshold_gray, 0)
                << "\n";
    }
    if (results.size() > 1)
      std::cout << "mean of " << results.size() << " images: " << fixed(mean, 2) << " deg, sd " << fixed(sd, 2)
                << " deg\n";
    if (!args.debug_dir.empty()) std::cout << "stage images written to " << args.debug_dir << '\n';
  });
}

const CommandRegistration registration{70, add};

}  // namespace
}  // namespace calbench::cli
