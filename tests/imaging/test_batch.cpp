#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "imaging/batch.hpp"
#include "imaging/image_file.hpp"
#include "tests/imaging/pile_fixtures.hpp"
#include "tests/support/run_command.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

TEST_CASE("The Student t quantile matches the closed forms at 1 and 2 degrees of freedom and the normal limit",
          "[statistics]") {
  for (const double p : {0.6, 0.9, 0.975, 0.995}) {
    INFO("p = " << p);
    // dof 1 is the Cauchy distribution; dof 2 has F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
    CHECK(im::student_t_quantile(p, 1.0) == Approx(std::tan(std::numbers::pi * (p - 0.5))).epsilon(1e-9));
    CHECK(im::student_t_quantile(p, 2.0) == Approx((2 * p - 1) / std::sqrt(2 * p * (1 - p))).epsilon(1e-9));
    CHECK(im::student_t_quantile(1.0 - p, 2.0) == Approx(-(2 * p - 1) / std::sqrt(2 * p * (1 - p))).epsilon(1e-9));
  }
  // Large dof: the normal quantile 1.959963985.
  CHECK(im::student_t_quantile(0.975, 1e7) == Approx(1.959963985).epsilon(1e-6));
  // dof 4: F(t) = 1/2 + (3/4) s (1 - s^2/3) with s = t / sqrt(4 + t^2); the quantile inverts it.
  const double t4 = im::student_t_quantile(0.975, 4.0), s = t4 / std::sqrt(4 + t4 * t4);
  CHECK(0.5 + 0.75 * s * (1 - s * s / 3) == Approx(0.975).epsilon(1e-10));
  CHECK_THROWS_AS(im::student_t_quantile(1.0, 3.0), std::invalid_argument);
}

TEST_CASE("A group summary gives the t interval of the mean and flags a value beyond 3 scaled MADs", "[unit]") {
  std::vector<double> v = {26.1, 26.5, 26.9, 26.3, 26.7, 26.4, 26.6, 26.2, 26.8, 26.5};
  const auto clean = im::summarise(v);
  CHECK(clean.n == 10);
  CHECK(clean.mean == Approx(26.5));
  CHECK(clean.outliers() == 0);
  CHECK(clean.ci95_high - clean.mean == Approx(clean.t_975 * clean.sd / std::sqrt(10.0)));
  CHECK(clean.mean_without_outliers == Approx(clean.mean));
  v.push_back(29.0);
  const auto flagged = im::summarise(v);
  REQUIRE(flagged.outlier.size() == 11);
  CHECK(flagged.outliers() == 1);
  CHECK(flagged.outlier.back());
  CHECK(flagged.mean_without_outliers == Approx(26.5));
  CHECK(flagged.median == Approx(26.5));
  // Fewer than 7 values: the MAD of so few flags ordinary scatter, so nothing is flagged.
  const std::vector<double> few = {27.69, 27.70, 28.12, 27.71, 29.5};
  CHECK(im::summarise(few).outliers() == 0);
  // One value: no spread, no interval, nothing flagged.
  const std::vector<double> one = {27.0};
  const auto single = im::summarise(one);
  CHECK(std::isnan(single.sd));
  CHECK(std::isnan(single.ci95_low));
  CHECK(single.outliers() == 0);
}

TEST_CASE("calbench image summarises a folder of 40 photographs in two directions and names each failure",
          "[cli]") {
  TemporaryFolder dir;
  const auto photos = dir.path / "photos";
  std::filesystem::create_directories(photos);
  // Two views of 20 repeats each; the truth of each image is drawn, one +X image is an outlier.
  std::mt19937_64 random(2024);
  std::uniform_real_distribution<double> spread(-1.0, 1.0);
  double truth_sum[2] = {0.0, 0.0};
  const std::string views[2] = {"px", "py"};
  const double centre[2] = {27.0, 29.5};
  const std::string outlier_name = (photos / "repose_px_07.png").string();
  for (int v = 0; v < 2; ++v)
    for (int i = 0; i < 20; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "repose_%s_%02d.png", views[v].c_str(), i);
      double left = centre[v] + spread(random), right = centre[v] + spread(random);
      if (v == 0 && i == 7) left = right = 37.0;
      truth_sum[v] += 0.5 * (left + right);
      im::write_image_atomically(photos / name,
                                 im::synthetic::make_pile_image(photograph(left, right, v == 1, 100 + 20 * v + i)).image);
    }
  std::ofstream(photos / "repose_px_broken.jpg") << "the card was pulled out while writing";
  im::write_image_atomically(photos / "repose_py_blank.png", cv::Mat(800, 1200, CV_8UC3, cv::Scalar(190, 192, 195)));
  std::ofstream(photos / "notes.txt") << "not an image name: not part of the batch";

  const auto out = dir.path / "report";
  const auto r = run_calbench("image " + photos.string() + " --group-by '_(p[xy])_' --out " + out.string() + " --json");
  INFO(r.err);
  CHECK(r.status == 1);  // some images failed, everything else is reported
  CHECK_THAT(r.err, Catch::Contains("2 of 42") && Catch::Contains("repose_px_broken.jpg") &&
                        Catch::Contains("repose_py_blank.png"));
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["n_images"] == 42);
  CHECK(j["n_measured"] == 40);
  REQUIRE(j["failed"].size() == 2);
  std::map<std::string, std::string> reasons;
  for (const auto& f : j["failed"]) reasons[std::filesystem::path(f["file"].get<std::string>()).filename()] = f["reason"];
  CHECK_THAT(reasons["repose_px_broken.jpg"], Catch::Contains("not an image"));
  CHECK_THAT(reasons["repose_py_blank.png"], Catch::Contains("no pile") && Catch::Contains("uniform"));

  REQUIRE(j["groups"].size() == 2);
  for (int v = 0; v < 2; ++v) {
    const auto& g = j["groups"][v];
    INFO("group " << views[v]);
    CHECK(g["group"] == views[v]);
    CHECK(g["n"] == 20);
    CHECK(g["failed"] == 1);
    // The group mean against the mean of the 20 truths; a single side is within 0.4 deg (README),
    // the mean of 20 much closer.
    CHECK(std::fabs(g["mean_angle_deg"].get<double>() - truth_sum[v] / 20.0) < 0.15);
    // The interval from the reported per-image angles, with t(0.975, 19) = 2.093024 (tables).
    std::vector<double> angles;
    for (const auto& image : j["images"])
      if (image["group"] == views[v]) angles.push_back(image["angle_deg"]);
    REQUIRE(angles.size() == 20);
    double mean = 0.0, ss = 0.0;
    for (const double a : angles) mean += a / 20.0;
    for (const double a : angles) ss += (a - mean) * (a - mean);
    const double sd = std::sqrt(ss / 19.0);
    CHECK(g["sd_angle_deg"].get<double>() == Approx(sd));
    CHECK(g["t_975"].get<double>() == Approx(2.093024).epsilon(1e-6));
    CHECK(g["ci95_low_deg"].get<double>() == Approx(mean - 2.093024 * sd / std::sqrt(20.0)).epsilon(1e-6));
    CHECK(g["ci95_high_deg"].get<double>() == Approx(mean + 2.093024 * sd / std::sqrt(20.0)).epsilon(1e-6));
  }
  REQUIRE(j["groups"][0]["outliers"].size() == 1);
  CHECK(j["groups"][0]["outliers"][0] == outlier_name);
  CHECK(j["groups"][1]["outliers"].empty());
  for (const auto& image : j["images"]) CHECK(image["outlier"] == (image["file"] == outlier_name));

  // The CSV has a row per image, failures included; the contact sheet shows each one.
  std::ifstream csv(out / "results.csv");
  std::string line;
  int rows = 0, failed_rows = 0;
  std::getline(csv, line);
  CHECK(line.rfind("file,group,status,left_deg", 0) == 0);
  while (std::getline(csv, line)) {
    ++rows;
    failed_rows += line.find(",failed,") != std::string::npos;
  }
  CHECK(rows == 42);
  CHECK(failed_rows == 2);
  std::ifstream html_in(out / "contact_sheet.html");
  std::stringstream html;
  html << html_in.rdbuf();
  CHECK_THAT(html.str(), Catch::Contains("repose_px_broken.jpg") && Catch::Contains("NOT MEASURED") &&
                             Catch::Contains("OUTLIER") && Catch::Contains("3 scaled MADs"));
  int thumbs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out / "thumbs")) thumbs += entry.path().extension() == ".png";
  CHECK(thumbs == 41);  // 40 fits and the blank frame's first stage; the broken file has none
}

TEST_CASE("calbench image --group-by with a malformed expression is an error naming the option", "[cli]") {
  TemporaryFolder dir;
  im::write_image_atomically(dir.path / "a.png", im::synthetic::make_pile_image(photograph(30.0, 30.0, false, 3)).image);
  const auto r = run_calbench("image " + dir.path.string() + " --group-by '(px'");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("--group-by") && Catch::Contains("(px"));
  CHECK(r.out.empty());
  const auto empty = dir.path / "empty";
  std::filesystem::create_directories(empty);
  const auto none = run_calbench("image " + empty.string());
  CHECK(none.status == 2);
  CHECK_THAT(none.err, Catch::Contains(empty.string()) && Catch::Contains("no image files"));
}
