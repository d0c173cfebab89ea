#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "imaging/image_file.hpp"
#include "tests/imaging/pile_fixtures.hpp"
#include "tests/support/run_command.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

TEST_CASE("calbench image --json reports each photograph's angles under the public keys", "[cli]") {
  TemporaryFolder dir;
  const auto a = dir.path / "pile_a.jpg", b = dir.path / "pile_b.png";
  im::write_image_atomically(a, im::synthetic::make_pile_image(photograph(26.0, 28.0, false, 21)).image);
  im::write_image_atomically(b, im::synthetic::make_pile_image(photograph(35.0, 33.0, true, 22)).image);
  const auto r = run_calbench("image --json " + a.string() + " " + b.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["images"].size() == 2);
  const double truth[2] = {27.0, 34.0};
  for (int i = 0; i < 2; ++i) {
    const auto& image = j["images"][i];
    for (const char* key : {"file", "left_deg", "right_deg", "angle_deg", "left_r2", "right_r2"})
      CHECK(image.contains(key));
    CHECK(image["file"] == (i == 0 ? a : b).string());
    const double left = image["left_deg"], right = image["right_deg"], angle = image["angle_deg"];
    CHECK(angle == Approx(0.5 * (left + right)));
    CHECK(std::fabs(angle - truth[i]) <= 0.5);
    CHECK(image["left_r2"].get<double>() > 0.95);
  }
  CHECK(j["images"][1]["polarity"] == "light");
  CHECK(j["mean_angle_deg"].get<double>() ==
        Approx(0.5 * (j["images"][0]["angle_deg"].get<double>() + j["images"][1]["angle_deg"].get<double>())));
}

TEST_CASE("calbench image writes the six stage images into --debug-dir and reports in words by default", "[cli]") {
  TemporaryFolder dir;
  const auto photo = dir.path / "heap.png";
  im::write_image_atomically(photo, im::synthetic::make_pile_image(photograph(30.0, 30.0, false, 23)).image);
  const auto stages = dir.path / "stages";
  const auto r = run_calbench("image " + photo.string() + " --debug-dir " + stages.string() + " --threshold otsu --polarity dark");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("angle of repose") && Catch::Contains("left") && Catch::Contains("R^2"));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(stages)) {
    CHECK(entry.path().extension() == ".png");
    CHECK(entry.path().filename().string().rfind("heap.", 0) == 0);
    ++files;
  }
  CHECK(files == 6);
}

TEST_CASE("calbench image exits with status 2 naming a bad file and prints no partial report", "[cli]") {
  TemporaryFolder dir;
  const auto good = dir.path / "good.png", bad = dir.path / "bad.jpg";
  im::write_image_atomically(good, im::synthetic::make_pile_image(photograph(30.0, 30.0, false, 24)).image);
  std::ofstream(bad) << "not an image";
  const auto r = run_calbench("image --json " + good.string() + " " + bad.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains(bad.string()));
  CHECK(r.out.empty());
  const auto roi = run_calbench("image " + good.string() + " --roi 0,0,50");
  CHECK(roi.status == 2);
  CHECK_THAT(roi.err, Catch::Contains("--roi"));
  const auto stages = dir.path / "stages";
  const auto cut = run_calbench("image " + good.string() + " --roi 0,500,1200,300 --debug-dir " + stages.string());
  CHECK(cut.status == 2);
  CHECK_THAT(cut.err, Catch::Contains("good.png") && Catch::Contains("top edge") && Catch::Contains("stages so far"));
  // The stages up to the failure are there to show why, each one whole.
  CHECK(std::filesystem::exists(stages / "good.c_binarised.png"));
  CHECK(!std::filesystem::exists(stages / "good.f_fit.png"));
}

TEST_CASE("calbench image with a scale bar reports pile height and base radius in millimetres", "[cli]") {
  TemporaryFolder dir;
  im::synthetic::PileImageSpec spec;  // smooth sides: the truth is the triangle with its rounded cap
  spec.left_angle_deg = 30.0;
  spec.right_angle_deg = 26.0;
  const auto pile = im::synthetic::make_pile_image(spec);
  const auto photo = dir.path / "scaled.png";
  im::write_image_atomically(photo, pile.image);
  // A 100 mm bar 300 px long (drawn nowhere: the points are what a user reads off the photograph).
  const auto r = run_calbench("image " + photo.string() + " --scale-mm 100 --scale-points 100,760,400,760 --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto image = nlohmann::json::parse(r.out)["images"][0];
  const double mm_per_px = 100.0 / 300.0;
  CHECK(image["mm_per_px"].get<double>() == Approx(mm_per_px));
  // The quadratic cap over the top 10% of the triangle peaks at 95% of its height.
  const double height_mm = (1.0 - 0.5 * spec.apex_cap_fraction) * pile.apex_height_px * mm_per_px;
  const double pi = 3.14159265358979323846;
  const double width_mm = pile.apex_height_px * (1.0 / std::tan(30.0 * pi / 180) + 1.0 / std::tan(26.0 * pi / 180)) * mm_per_px;
  CHECK(image["pile_height_mm"].get<double>() == Approx(height_mm).epsilon(0.005));
  CHECK(image["base_radius_mm"].get<double>() == Approx(0.5 * width_mm).epsilon(0.005));
  const auto half = run_calbench("image " + photo.string() + " --scale-mm 100");
  CHECK(half.status == 2);
  CHECK_THAT(half.err, Catch::Contains("--scale-points"));
  const auto same = run_calbench("image " + photo.string() + " --scale-mm 100 --scale-points 5,5,5,5");
  CHECK(same.status == 2);
  CHECK_THAT(same.err, Catch::Contains("'5,5,5,5'"));
}
