// `calbench image PHOTO...`: the angle of repose of each photographed (or rendered) pile, by the
// imaging pipeline of imaging/repose_image.hpp (the paper's section 2.4.1, Figure 6). With --json:
//
//   {"images": [{"file": ..., "left_deg": ..., "right_deg": ..., "angle_deg": ..., "left_r2": ...,
//                "right_r2": ..., ...more keys}], "mean_angle_deg": ..., "sd_angle_deg": ...}
//
// angle_deg is the mean of the two one-sided angles. Every file is measured before anything is
// printed, so a bad file (named in the message, exit status 2) leaves no partial report.
//
// A batch (a folder among the PHOTO arguments, or --group-by, or --out) measures every image it
// can: an image that cannot be measured is listed under "failed" with the reason, the groups are
// summarised (mean, sd, n, Student t 95% interval, outliers by 3 scaled MADs: imaging/batch.hpp),
// --out writes results.csv, contact_sheet.html and its thumbnails, and the exit status is 1 if any
// image failed (after everything else is written). See docs/imaging.md.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "imaging/batch.hpp"
#include "imaging/image_file.hpp"
#include "imaging/lens.hpp"
#include "imaging/repose_image.hpp"

namespace calbench::cli {
namespace {

namespace im = calbench::imaging;

struct ImageArgs {
  std::vector<std::string> photos;
  std::string roi, debug_dir, threshold = "otsu", polarity = "auto", illumination = "polynomial";
  std::string group_by, out_dir, level = "on", toe_strays = "off", camera_file;
  std::optional<im::CameraModel> camera;
  double scale_mm = 0.0, mm_per_px = 0.0;
  std::string scale_points;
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

nlohmann::ordered_json to_json(const std::string& file, const im::ReposeImageResult& r, bool undistorted,
                               double mm_per_px) {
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
  j["base_width_px"] = r.right_toe_x_px - r.left_toe_x_px;
  j["base_strip"] = r.base_strip;
  j["polarity"] = std::string(im::to_string(r.polarity));
  j["threshold_gray"] = r.threshold_gray;
  j["working_scale"] = r.working_scale;
  j["image_width_px"] = r.image_size.width;
  j["image_height_px"] = r.image_size.height;
  j["roll_deg"] = r.roll_deg;
  j["base_line_found"] = r.base_line_found;
  j["levelled"] = r.levelled;
  j["excluded_pieces"] = r.excluded_pieces;
  j["excluded_area_px"] = r.excluded_area_px;
  j["toe_stray_columns"] = r.toe_stray_columns;
  j["undistorted"] = undistorted;
  j["view_elevation_deg"] = r.view_elevation_deg;
  j["elevation_bias_deg"] = r.elevation_bias_deg;
  j["warnings"] = r.warnings;
  if (mm_per_px > 0.0) {
    j["mm_per_px"] = mm_per_px;
    j["pile_height_mm"] = r.height_px * mm_per_px;
    j["base_width_mm"] = (r.right_toe_x_px - r.left_toe_x_px) * mm_per_px;
    j["base_radius_mm"] = 0.5 * (r.right_toe_x_px - r.left_toe_x_px) * mm_per_px;
  }
  return j;
}

// One photograph, undistorted first if a camera model is given (then decoded in full: the model
// is for the full frame).
im::ReposeImageResult measure_one(const std::string& photo, const im::ReposeImageOptions& options,
                                  const std::optional<im::CameraModel>& camera, im::ReposeImageStages* stages) {
  if (!camera) return im::measure_repose_image_file(photo, options, stages);
  const std::string where = "'" + photo + "'";
  return im::measure_repose_image(im::undistort_image(im::read_image(photo), *camera, where), options, where, stages);
}

nlohmann::ordered_json camera_json(const ImageArgs& args) {
  return {{"file", args.camera_file}, {"rms_reprojection_px", args.camera->rms_px}, {"k1", args.camera->k1},
          {"k2", args.camera->k2}};
}

// ---- batches --------------------------------------------------------------------------------

bool is_image_name(const std::filesystem::path& path) {
  static const std::set<std::string> extensions = {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp",
                                                   ".webp", ".pgm", ".ppm", ".pnm", ".jp2"};
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extensions.count(ext) > 0;
}

// The PHOTO arguments with each folder replaced by its image files (by extension, sorted by name,
// not recursive). A folder without images is an error naming it.
std::vector<std::string> expand_photos(const std::vector<std::string>& photos, bool& any_folder) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  any_folder = false;
  for (const auto& photo : photos) {
    std::error_code ec;
    if (!fs::is_directory(photo, ec)) {
      out.push_back(photo);
      continue;
    }
    any_folder = true;
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(photo, ec))
      if (!entry.is_directory() && is_image_name(entry.path())) found.push_back(entry.path().string());
    if (ec) throw InputError("'" + photo + "': the folder cannot be listed (" + ec.message() + ")");
    if (found.empty())
      throw InputError("'" + photo + "': the folder holds no image files (expected .png, .jpg, .tif, ... files)");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

struct BatchEntry {
  std::string file, group, stem;
  std::optional<im::ReposeImageResult> result;
  std::string reason;  ///< why it could not be measured (result empty)
  bool outlier = false;
  std::string thumbnail;  ///< relative to --out, empty if none
};

struct GroupSummary {
  std::string name;
  std::vector<std::size_t> members;  ///< indices of measured entries
  im::SampleSummary angle;
  double left_mean = 0.0, right_mean = 0.0;
};

nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string html_text(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number_text(double v, int digits) { return std::isfinite(v) ? fixed(v, digits) : std::string("-"); }

const char* const outlier_rule =
    "more than 3 scaled MADs from the group median: |angle - median| > 3 * 1.4826 * median(|angle - median|); "
    "flagged, not removed; groups of fewer than 7 images flag nothing";

std::string batch_csv(const std::vector<BatchEntry>& entries) {
  std::ostringstream csv;
  csv << "file,group,status,left_deg,right_deg,angle_deg,left_r2,right_r2,pile_height_px,outlier,reason\n";
  for (const auto& e : entries) {
    csv << csv_field(e.file) << ',' << csv_field(e.group) << ',';
    if (e.result) {
      const auto& r = *e.result;
      csv << "measured," << fixed(r.left.angle_deg, 4) << ',' << fixed(r.right.angle_deg, 4) << ','
          << fixed(r.angle_deg(), 4) << ',' << fixed(r.left.line.r_squared, 5) << ','
          << fixed(r.right.line.r_squared, 5) << ',' << fixed(r.height_px, 1) << ',' << (e.outlier ? "yes" : "no")
          << ",\n";
    } else {
      csv << "failed,,,,,,,," << csv_field(e.reason) << '\n';
    }
  }
  return csv.str();
}

std::string batch_html(const std::vector<BatchEntry>& entries, const std::vector<GroupSummary>& groups) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>calbench image: contact sheet</title>\n"
       "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}td,th{border:1px solid #bbb;"
       "padding:2px 6px;text-align:right}figure{display:inline-block;margin:4px;padding:4px;border:3px solid #ddd;"
       "vertical-align:top;width:250px;font-size:12px}figure img{width:240px}figure.outlier{border-color:#e08000}"
       "figure.failed{border-color:#d00000}</style></head><body>\n"
       "<h1>Angle of repose: contact sheet</h1>\n<table><tr><th>group</th><th>n</th><th>mean [deg]</th>"
       "<th>sd [deg]</th><th>95% interval of the mean (Student t) [deg]</th><th>left mean</th><th>right mean</th>"
       "<th>outliers</th><th>failed</th></tr>\n";
  for (const auto& g : groups) {
    std::size_t failed = 0;
    for (const auto& e : entries)
      if (!e.result && e.group == g.name) ++failed;
    h << "<tr><td style=\"text-align:left\">" << html_text(g.name) << "</td><td>" << g.angle.n << "</td><td>"
      << number_text(g.angle.mean, 2) << "</td><td>" << number_text(g.angle.sd, 2) << "</td><td>"
      << number_text(g.angle.ci95_low, 2) << " to " << number_text(g.angle.ci95_high, 2) << "</td><td>"
      << number_text(g.left_mean, 2) << "</td><td>" << number_text(g.right_mean, 2) << "</td><td>"
      << g.angle.outliers() << "</td><td>" << failed << "</td></tr>\n";
  }
  h << "</table>\n<p>Outliers (orange frame): " << html_text(outlier_rule)
    << ". Images that could not be measured have a red frame and the reason.</p>\n";
  for (const auto& e : entries) {
    const char* kind = !e.result ? "failed" : e.outlier ? "outlier" : "measured";
    h << "<figure class=\"" << kind << "\">";
    if (!e.thumbnail.empty()) h << "<img src=\"" << html_text(e.thumbnail) << "\" alt=\"" << html_text(e.file) << "\">";
    h << "<figcaption><b>" << html_text(e.file) << "</b><br>group " << html_text(e.group) << "<br>";
    if (e.result)
      h << "angle " << fixed(e.result->angle_deg(), 2) << " deg (left " << fixed(e.result->left.angle_deg, 2)
        << ", right " << fixed(e.result->right.angle_deg, 2) << ")" << (e.outlier ? "<br><b>OUTLIER</b>" : "");
    else
      h << "<b>NOT MEASURED</b>: " << html_text(e.reason);
    h << "</figcaption></figure>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

void run_batch(const ImageArgs& args, const im::ReposeImageOptions& options, const std::vector<std::string>& photos) {
  std::optional<std::regex> pattern;
  if (!args.group_by.empty()) {
    try {
      pattern.emplace(args.group_by, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw InputError("--group-by '" + args.group_by + "' is not a valid regular expression (" + e.what() +
                       "; expected e.g. '^(px|py)_', the first capture group naming the group)");
    }
  }
  const bool thumbnails = !args.out_dir.empty();
  std::vector<BatchEntry> entries;
  std::map<std::string, int> stems;
  for (const auto& photo : photos) {
    BatchEntry e;
    e.file = photo;
    e.stem = std::filesystem::path(photo).stem().string();
    if (const int seen = stems[e.stem]++; seen > 0) e.stem += "_" + std::to_string(seen + 1);
    e.group = "all";
    if (pattern) {
      const std::string name = std::filesystem::path(photo).filename().string();
      std::smatch m;
      if (!std::regex_search(name, m, *pattern)) {
        e.group.clear();
        e.reason = "the file name does not match --group-by '" + args.group_by + "'";
        entries.push_back(e);
        continue;
      }
      e.group = m.size() > 1 && m[1].matched ? m[1].str() : m[0].str();
    }
    im::ReposeImageStages stages;
    const bool keep = thumbnails || !args.debug_dir.empty();
    try {
      e.result = measure_one(photo, options, args.camera, keep ? &stages : nullptr);
    } catch (const std::exception& error) {
      e.reason = error.what();
    }
    if (!args.debug_dir.empty() && !stages.named().empty()) im::write_stages(stages, args.debug_dir, e.stem);
    if (e.result)
      for (const auto& w : e.result->warnings) std::cerr << "calbench: warning: " << photo << ": " << w << '\n';
    if (thumbnails) {
      const cv::Mat small = im::stage_thumbnail(stages, 240);
      if (!small.empty()) {
        e.thumbnail = "thumbs/" + e.stem + ".png";
        im::write_image_atomically(std::filesystem::path(args.out_dir) / e.thumbnail, small);
      }
    }
    entries.push_back(std::move(e));
  }

  // Groups in the order they first appear; a failed image counts towards its group's failures.
  std::vector<GroupSummary> groups;
  std::map<std::string, std::size_t> group_index;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (!entries[i].result) continue;
    auto [it, added] = group_index.emplace(entries[i].group, groups.size());
    if (added) groups.push_back({entries[i].group, {}, {}});
    groups[it->second].members.push_back(i);
  }
  std::vector<double> all_angles;
  for (auto& g : groups) {
    std::vector<double> angles;
    g.left_mean = g.right_mean = 0.0;
    for (const std::size_t i : g.members) {
      angles.push_back(entries[i].result->angle_deg());
      g.left_mean += entries[i].result->left.angle_deg / static_cast<double>(g.members.size());
      g.right_mean += entries[i].result->right.angle_deg / static_cast<double>(g.members.size());
    }
    g.angle = im::summarise(angles);
    for (std::size_t k = 0; k < g.members.size(); ++k) entries[g.members[k]].outlier = g.angle.outlier[k];
    all_angles.insert(all_angles.end(), angles.begin(), angles.end());
  }
  std::vector<const BatchEntry*> failed;
  for (const auto& e : entries)
    if (!e.result) failed.push_back(&e);

  if (!args.out_dir.empty()) {
    const std::filesystem::path out(args.out_dir);
    write_file_atomically(out / "results.csv", batch_csv(entries));
    write_file_atomically(out / "contact_sheet.html", batch_html(entries, groups));
  }
  const std::optional<im::SampleSummary> overall =
      all_angles.empty() ? std::nullopt : std::optional<im::SampleSummary>(im::summarise(all_angles));

  if (args.json) {
    nlohmann::ordered_json j;
    j["images"] = nlohmann::ordered_json::array();
    for (const auto& e : entries) {
      if (!e.result) continue;
      auto image = to_json(e.file, *e.result, args.camera.has_value(), args.mm_per_px);
      image["group"] = e.group;
      image["outlier"] = e.outlier;
      if (!e.thumbnail.empty()) image["thumbnail"] = e.thumbnail;
      j["images"].push_back(image);
    }
    j["mean_angle_deg"] = overall ? number_or_null(overall->mean) : nullptr;
    j["sd_angle_deg"] = overall ? number_or_null(overall->sd) : nullptr;
    j["groups"] = nlohmann::ordered_json::array();
    for (const auto& g : groups) {
      nlohmann::ordered_json gj;
      gj["group"] = g.name;
      gj["n"] = g.angle.n;
      gj["mean_angle_deg"] = g.angle.mean;
      gj["sd_angle_deg"] = number_or_null(g.angle.sd);
      gj["sem_angle_deg"] = number_or_null(g.angle.sem);
      gj["t_975"] = number_or_null(g.angle.t_975);
      gj["ci95_low_deg"] = number_or_null(g.angle.ci95_low);
      gj["ci95_high_deg"] = number_or_null(g.angle.ci95_high);
      gj["median_angle_deg"] = g.angle.median;
      gj["mad_scaled_deg"] = g.angle.mad_scaled;
      gj["left_mean_deg"] = g.left_mean;
      gj["right_mean_deg"] = g.right_mean;
      gj["outliers"] = nlohmann::ordered_json::array();
      for (std::size_t k = 0; k < g.members.size(); ++k)
        if (g.angle.outlier[k]) gj["outliers"].push_back(entries[g.members[k]].file);
      gj["mean_angle_without_outliers_deg"] = number_or_null(g.angle.mean_without_outliers);
      std::size_t group_failed = 0;
      for (const auto* e : failed) group_failed += e->group == g.name;
      gj["failed"] = group_failed;
      j["groups"].push_back(gj);
    }
    j["outlier_rule"] = outlier_rule;
    if (args.camera) j["camera"] = camera_json(args);
    j["failed"] = nlohmann::ordered_json::array();
    for (const auto* e : failed) j["failed"].push_back({{"file", e->file}, {"group", e->group}, {"reason", e->reason}});
    j["n_images"] = entries.size();
    j["n_measured"] = entries.size() - failed.size();
    j["n_failed"] = failed.size();
    if (!args.out_dir.empty()) {
      j["csv"] = (std::filesystem::path(args.out_dir) / "results.csv").string();
      j["contact_sheet"] = (std::filesystem::path(args.out_dir) / "contact_sheet.html").string();
    }
    std::cout << j.dump(2) << '\n';
  } else {
    for (const auto& e : entries) {
      std::cout << e.file << " [" << e.group << "]: ";
      if (e.result)
        std::cout << fixed(e.result->angle_deg(), 2) << " deg (left " << fixed(e.result->left.angle_deg, 2)
                  << ", right " << fixed(e.result->right.angle_deg, 2) << ")" << (e.outlier ? "  OUTLIER" : "") << '\n';
      else
        std::cout << "NOT MEASURED: " << e.reason << '\n';
    }
    for (const auto& g : groups) {
      std::cout << "group " << g.name << ": n " << g.angle.n << ", mean " << fixed(g.angle.mean, 2) << " deg, sd "
                << number_text(g.angle.sd, 2) << " deg, 95% interval of the mean " << number_text(g.angle.ci95_low, 2)
                << " to " << number_text(g.angle.ci95_high, 2) << " deg (Student t, " << g.angle.n - 1
                << " dof); left " << fixed(g.left_mean, 2) << ", right " << fixed(g.right_mean, 2) << "; "
                << g.angle.outliers() << " outlier(s)\n";
    }
    std::cout << "outliers: " << outlier_rule << '\n';
    if (!args.out_dir.empty())
      std::cout << "wrote " << (std::filesystem::path(args.out_dir) / "results.csv").string() << " and "
                << (std::filesystem::path(args.out_dir) / "contact_sheet.html").string() << '\n';
  }
  if (!failed.empty()) {
    std::string names;
    for (const auto* e : failed) names += (names.empty() ? "" : ", ") + e->file;
    throw std::runtime_error("calbench image: " + std::to_string(failed.size()) + " of " +
                             std::to_string(entries.size()) + " images could not be measured: " + names);
  }
}

// `calbench image calibrate BOARD... --pattern 9x6 --square-mm 20 --out camera.toml`.
void add_calibrate(CLI::App& image) {
  struct CalibrateArgs {
    std::vector<std::string> photos;
    std::string pattern = "9x6", out;
    double square_mm = 0.0;
    bool json = false;
  };
  static CalibrateArgs a;
  auto* cmd = image.add_subcommand(
      "calibrate", "Fit a camera model (lens distortion) to photographs of a checkerboard, for `calbench image --camera`");
  cmd->add_option("PHOTO", a.photos, "Checkerboard photographs from the camera and lens setting of the pile photographs")
      ->required();
  cmd->add_option("--pattern", a.pattern, "Inner corners COLUMNSxROWS (default 9x6)");
  cmd->add_option("--square-mm", a.square_mm, "Side of a square [mm]")->required();
  cmd->add_option("--out", a.out, "Camera model file to write (TOML)")->required();
  cmd->add_flag("--json", a.json, "Write JSON instead of the report");
  cmd->callback([] {
    const cv::Size pattern = im::parse_pattern(a.pattern, "--pattern");
    if (!(a.square_mm > 0.0)) throw InputError("--square-mm " + short_number(a.square_mm) + ": expected a positive length");
    std::vector<std::filesystem::path> paths(a.photos.begin(), a.photos.end());
    std::vector<im::CalibrationView> views;
    const im::CameraModel model = im::calibrate_camera(paths, pattern, a.square_mm, &views);
    write_file_atomically(a.out, im::camera_model_toml(model));
    if (a.json) {
      nlohmann::ordered_json j;
      j["camera"] = a.out;
      j["rms_reprojection_px"] = model.rms_px;
      j["views"] = model.views;
      j["fx_px"] = model.fx;
      j["fy_px"] = model.fy;
      j["cx_px"] = model.cx;
      j["cy_px"] = model.cy;
      j["k1"] = model.k1;
      j["k2"] = model.k2;
      j["p1"] = model.p1;
      j["p2"] = model.p2;
      j["k3"] = model.k3;
      j["not_found"] = nlohmann::ordered_json::array();
      for (const auto& v : views)
        if (!v.found) j["not_found"].push_back({{"file", v.file}, {"reason", v.reason}});
      std::cout << j.dump(2) << '\n';
      return;
    }
    for (const auto& v : views)
      if (!v.found) std::cout << v.file << ": not used: " << v.reason << '\n';
    std::cout << "camera model from " << model.views << " of " << views.size() << " photographs: RMS reprojection error "
              << fixed(model.rms_px, 3) << " px; fx " << fixed(model.fx, 1) << ", fy " << fixed(model.fy, 1)
              << ", cx " << fixed(model.cx, 1) << ", cy " << fixed(model.cy, 1) << " px; k1 " << fixed(model.k1, 4)
              << ", k2 " << fixed(model.k2, 4) << ", p1 " << fixed(model.p1, 5) << ", p2 " << fixed(model.p2, 5)
              << ", k3 " << fixed(model.k3, 4) << "\nwrote " << a.out << '\n';
  });
}

void add(CLI::App& root) {
  static ImageArgs args;
  auto* cmd = root.add_subcommand(
      "image", "Measure the angle of repose of piles in photographs or rendered views (paper section 2.4.1)");
  cmd->add_option("PHOTO", args.photos, "Image files (PNG, JPEG, TIFF, ...), one pile each, base line horizontal")
      ;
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
  cmd->add_option("--level", args.level,
                  "on: find the base line and rotate a rolled photograph level before measuring (the roll is "
                  "reported) | off: image rows are horizontal (default on)");
  cmd->add_option("--toe-strays", args.toe_strays,
                  "on: leave a stray lying on a toe (an excursion above the side's line starting in the lowest 40% "
                  "of the band) out of that side's fit | off (default off: the rule can take a rough flank for a stray)");
  cmd->add_option("--camera", args.camera_file,
                  "Camera model (TOML from `calbench image calibrate`): undistort each photograph before measuring");
  cmd->add_option("--scale-mm", args.scale_mm,
                  "Known length [mm] between the two --scale-points (a ruler or scale bar in the photograph): "
                  "reports pile height and base radius in mm");
  cmd->add_option("--scale-points", args.scale_points,
                  "x1,y1,x2,y2: the ends of the --scale-mm length, in pixels of the photograph (after --camera)");
  cmd->add_option("--group-by", args.group_by,
                  "Batch: group the images by this regular expression on the file name (first capture group, "
                  "else the whole match, names the group), e.g. '_(x|y)_'");
  cmd->add_option("--out", args.out_dir,
                  "Batch: write results.csv, contact_sheet.html and thumbs/ into DIR (each file whole or not at all)");
  cmd->add_flag("--json", args.json, "Write JSON instead of the report");
  add_calibrate(*cmd);
  cmd->callback([cmd] {
    if (cmd->got_subcommand("calibrate")) return;
    if (args.photos.empty()) throw InputError("calbench image: expected at least one PHOTO (an image file or a folder)");
    if (!args.camera_file.empty()) args.camera = im::read_camera_model(args.camera_file);
    if ((args.scale_mm != 0.0) != !args.scale_points.empty())
      throw InputError("--scale-mm and --scale-points go together (a known length and its two ends in the photograph)");
    if (!args.scale_points.empty()) args.mm_per_px = im::parse_scale(args.scale_mm, args.scale_points, "--scale-points");
    auto options = args.options;
    options.threshold = im::Threshold::parse(args.threshold, "--threshold");
    options.polarity = im::parse_polarity(args.polarity, "--polarity");
    options.illumination = im::parse_illumination(args.illumination, "--illumination");
    if (args.level != "on" && args.level != "off")
      throw InputError("--level '" + args.level + "': expected on or off");
    options.level = args.level == "on";
    if (args.toe_strays != "on" && args.toe_strays != "off")
      throw InputError("--toe-strays '" + args.toe_strays + "': expected on or off");
    options.cut_toe_strays = args.toe_strays == "on";
    if (!args.roi.empty()) options.roi = im::parse_roi(args.roi, "--roi");
    options.validate("calbench image");

    bool any_folder = false;
    const std::vector<std::string> photos = expand_photos(args.photos, any_folder);
    if (any_folder || !args.group_by.empty() || !args.out_dir.empty()) {
      run_batch(args, options, photos);
      return;
    }

    std::vector<im::ReposeImageResult> results;
    std::map<std::string, int> stems;
    for (const auto& photo : args.photos) {
      im::ReposeImageStages stages;
      im::ReposeImageStages* keep = args.debug_dir.empty() ? nullptr : &stages;
      std::string stem = std::filesystem::path(photo).stem().string();
      if (const int seen = stems[stem]++; seen > 0) stem += "_" + std::to_string(seen + 1);
      try {
        results.push_back(measure_one(photo, options, args.camera, keep));
      } catch (const std::invalid_argument& e) {
        if (!keep || stages.named().empty()) throw;
        im::write_stages(stages, args.debug_dir, stem);
        throw InputError(std::string(e.what()) + " (the stages so far are in " + args.debug_dir + ")");
      }
      if (keep) im::write_stages(stages, args.debug_dir, stem);
      for (const auto& w : results.back().warnings) std::cerr << "calbench: warning: " << photo << ": " << w << '\n';
    }

    double mean = 0.0, sd = 0.0;
    for (const auto& r : results) mean += r.angle_deg();
    mean /= static_cast<double>(results.size());
    for (const auto& r : results) sd += (r.angle_deg() - mean) * (r.angle_deg() - mean);
    sd = results.size() > 1 ? std::sqrt(sd / static_cast<double>(results.size() - 1)) : 0.0;

    if (args.json) {
      nlohmann::ordered_json j;
      j["images"] = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < results.size(); ++i) j["images"].push_back(to_json(args.photos[i], results[i], args.camera.has_value(), args.mm_per_px));
      j["mean_angle_deg"] = mean;
      j["sd_angle_deg"] = sd;
      if (args.camera) j["camera"] = camera_json(args);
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
      if (r.levelled) std::cout << "  levelled: the camera was rolled by " << fixed(r.roll_deg, 2) << " deg\n";
      if (r.excluded_pieces > 0 || r.toe_stray_columns > 0)
        std::cout << "  excluded: " << r.excluded_pieces << " object(s) on the plate, " << r.toe_stray_columns
                  << " column(s) of a stray on a toe\n";
      if (args.mm_per_px > 0.0)
        std::cout << "  pile height " << fixed(r.height_px * args.mm_per_px, 1) << " mm, base radius "
                  << fixed(0.5 * (r.right_toe_x_px - r.left_toe_x_px) * args.mm_per_px, 1) << " mm\n";
    }
    if (results.size() > 1)
      std::cout << "mean of " << results.size() << " images: " << fixed(mean, 2) << " deg, sd " << fixed(sd, 2)
                << " deg\n";
    if (!args.debug_dir.empty()) std::cout << "stage images written to " << args.debug_dir << '\n';
    if (args.camera)
      std::cout << "undistorted with " << args.camera_file << " (RMS reprojection error " << fixed(args.camera->rms_px, 3)
                << " px)\n";
  });
}

const CommandRegistration registration{70, add};

}  // namespace
}  // namespace calbench::cli
