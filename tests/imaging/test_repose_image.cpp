#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imaging/image_file.hpp"
#include "imaging/repose_image.hpp"
#include "tests/imaging/pile_fixtures.hpp"
#include "tests/support/run_command.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;
using calbench::test::TemporaryFolder;

namespace {

// The message of the std::invalid_argument `f` throws, or "" if it throws none.
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

cv::Mat smooth_pile(double left, double right, bool light = false) {
  im::synthetic::PileImageSpec s;
  s.left_angle_deg = left;
  s.right_angle_deg = right;
  s.light_pile = light;
  return im::synthetic::make_pile_image(s).image;
}

}  // namespace

TEST_CASE("A file that is not an image, a missing file and an empty file are errors naming the file", "[unit]") {
  TemporaryFolder dir;
  const auto text = dir.path / "notes.jpg";
  std::ofstream(text) << "these are field notes, not a photograph\n";
  const auto empty = dir.path / "empty.png";
  std::ofstream{empty};
  const auto missing = dir.path / "missing.png";
  for (const auto& path : {text, empty, missing}) {
    const auto m = message_of([&] { im::measure_repose_image_file(path, {}); });
    INFO(m);
    CHECK_THAT(m, Catch::Contains(path.string()));
  }
  CHECK_THAT(message_of([&] { im::read_image(text); }), Catch::Contains("not an image"));
  CHECK_THAT(message_of([&] { im::read_image(missing); }), Catch::Contains("no such file"));
}

TEST_CASE("An image with no pile is an error saying so", "[unit]") {
  const cv::Mat uniform(600, 900, CV_8UC3, cv::Scalar(200, 200, 200));
  CHECK_THAT(message_of([&] { im::measure_repose_image(uniform, {}, "blank.png"); }),
             Catch::Contains("blank.png") && Catch::Contains("no pile") && Catch::Contains("uniform"));
  cv::Mat speck = uniform.clone();
  cv::circle(speck, {450, 300}, 12, cv::Scalar(30, 30, 30), cv::FILLED);
  CHECK_THAT(message_of([&] { im::measure_repose_image(speck, {}, "speck.png"); }),
             Catch::Contains("speck.png") && Catch::Contains("no pile") && Catch::Contains("covers"));
  // Bands across the frame are an object, but not a pile.
  cv::Mat stripes = uniform.clone();
  cv::rectangle(stripes, cv::Rect(100, 200, 700, 120), cv::Scalar(30, 30, 30), cv::FILLED);
  CHECK_THAT(message_of([&] { im::measure_repose_image(stripes, {}, "box.png"); }), Catch::Contains("box.png"));
}

TEST_CASE("A pile cut by the frame is an error naming the edge, where the fit would be meaningless", "[unit]") {
  const cv::Mat pile = smooth_pile(30.0, 30.0);
  im::ReposeImageOptions cut_left;
  cut_left.roi = cv::Rect(300, 0, 900, 800);
  CHECK_THAT(message_of([&] { im::measure_repose_image(pile, cut_left, "left.png"); }),
             Catch::Contains("left.png") && Catch::Contains("left edge"));
  im::ReposeImageOptions cut_right;
  cut_right.roi = cv::Rect(0, 0, 900, 800);
  CHECK_THAT(message_of([&] { im::measure_repose_image(pile, cut_right, "right.png"); }), Catch::Contains("right edge"));
  im::ReposeImageOptions cut_top;
  cut_top.roi = cv::Rect(0, 500, 1200, 300);
  CHECK_THAT(message_of([&] { im::measure_repose_image(pile, cut_top, "top.png"); }),
             Catch::Contains("top edge") && Catch::Contains("apex"));
  // Only the toe cut off (below 15% of the height) leaves both fits intact.
  im::ReposeImageOptions toe_only;
  toe_only.roi = cv::Rect(100, 0, 1000, 800);
  const auto r = im::measure_repose_image(pile, toe_only, "toe.png");
  CHECK(r.left.angle_deg == Approx(30.0).margin(0.1));
}

TEST_CASE("Options out of range and malformed option text are errors naming the option and the value", "[unit]") {
  const cv::Mat pile = smooth_pile(30.0, 30.0);
  im::ReposeImageOptions outside;
  outside.roi = cv::Rect(1000, 0, 400, 800);
  CHECK_THAT(message_of([&] { im::measure_repose_image(pile, outside, "p.png"); }),
             Catch::Contains("roi = 1000,0,400,800") && Catch::Contains("1200 x 800"));
  CHECK_THAT(message_of([] { im::parse_roi("10,20,30", "--roi"); }), Catch::Contains("'10,20,30'"));
  CHECK_THAT(message_of([] { im::parse_roi("10,20,-3,4", "--roi"); }), Catch::Contains("out of range"));
  CHECK_THAT(message_of([] { im::Threshold::parse("bright", "--threshold"); }), Catch::Contains("'bright'"));
  CHECK_THAT(message_of([] { im::Threshold::parse("300", "--threshold"); }), Catch::Contains("[0, 255]"));
  CHECK_THAT(message_of([] { im::parse_polarity("dim", "--polarity"); }), Catch::Contains("'dim'"));
  im::ReposeImageOptions bad_sigma;
  bad_sigma.denoise_sigma_px = -1.0;
  CHECK_THAT(message_of([&] { im::measure_repose_image(pile, bad_sigma, "p.png"); }),
             Catch::Contains("denoise_sigma_px") && Catch::Contains("-1"));
  CHECK(im::parse_roi("10,20,30,40", "--roi") == cv::Rect(10, 20, 30, 40));
  CHECK(im::Threshold::parse("87.5", "--threshold").level_gray == 87.5);
}

TEST_CASE("Every stage image is produced and written whole, and the stages so far survive a failure", "[unit]") {
  TemporaryFolder dir;
  const auto pile = im::synthetic::make_pile_image(photograph(30.0, 32.0, false, 5));
  im::ReposeImageStages stages;
  im::measure_repose_image(pile.image, {}, "pile", &stages);
  const auto written = im::write_stages(stages, dir.path, "pile");
  REQUIRE(written.size() == 6);
  const char* names[] = {"a_preprocessed", "b_grayscale", "c_binarised", "d_filled", "e_boundary", "f_fit"};
  for (int i = 0; i < 6; ++i) {
    CHECK(written[i] == dir.path / (std::string("pile.") + names[i] + ".png"));
    const cv::Mat back = cv::imread(written[i].string(), cv::IMREAD_UNCHANGED);
    CHECK(back.size() == pile.image.size());
  }
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path)) files += entry.is_regular_file();
  CHECK(files == 6);  // no temporary left behind
  // The fit stage is the input with the lines drawn on it, so it differs from the input.
  CHECK(cv::norm(stages.fit, stages.preprocessed, cv::NORM_L1) > 0.0);

  im::ReposeImageStages partial;
  im::ReposeImageOptions cut;
  cut.roi = cv::Rect(0, 500, 1200, 300);
  CHECK_THROWS_AS(im::measure_repose_image(pile.image, cut, "cut", &partial), std::invalid_argument);
  CHECK(!partial.binarised.empty());
  CHECK(partial.fit.empty());
}

TEST_CASE("Polarity is detected for dark and light piles, and the wrong polarity is refused", "[unit]") {
  CHECK(im::measure_repose_image(smooth_pile(30, 30, false), {}, "dark").polarity == im::Polarity::dark);
  CHECK(im::measure_repose_image(smooth_pile(30, 30, true), {}, "light").polarity == im::Polarity::light);
  im::ReposeImageOptions forced;
  forced.polarity = im::Polarity::light;
  CHECK_THROWS_AS(im::measure_repose_image(smooth_pile(30, 30, false), forced, "dark"), std::invalid_argument);
}

TEST_CASE("Fixed and adaptive thresholds measure an unevenly lit pile without illumination correction", "[unit]") {
  auto spec = photograph(28.0, 31.0, false, 9);
  spec.bump_radius_min_px = spec.bump_radius_max_px = 0.0;
  spec.clutter = false;
  const auto pile = im::synthetic::make_pile_image(spec);
  im::ReposeImageOptions adaptive;
  adaptive.illumination = im::IlluminationCorrection::off;
  adaptive.threshold = im::Threshold::parse("adaptive", "test");
  const auto a = im::measure_repose_image(pile.image, adaptive, "adaptive");
  CHECK(a.left.angle_deg == Approx(28.0).margin(0.2));
  CHECK(a.right.angle_deg == Approx(31.0).margin(0.2));
  im::ReposeImageOptions fixed;
  fixed.threshold = im::Threshold::parse("100", "test");
  const auto f = im::measure_repose_image(pile.image, fixed, "fixed");
  CHECK(f.threshold_gray == 100.0);
  CHECK(f.left.angle_deg == Approx(28.0).margin(0.2));
  CHECK(f.right.angle_deg == Approx(31.0).margin(0.2));
}

TEST_CASE("Angles and positions do not depend on the working scale or the region of interest", "[unit]") {
  const auto pile = im::synthetic::make_pile_image(photograph(24.0, 35.0, true, 11));
  im::ReposeImageOptions full;
  full.working_max_px = 0.0;
  im::ReposeImageOptions reduced;
  reduced.working_max_px = 700.0;
  const auto a = im::measure_repose_image(pile.image, full, "full");
  const auto b = im::measure_repose_image(pile.image, reduced, "reduced");
  CHECK(b.working_scale == Approx(700.0 / 1200.0).epsilon(1e-3));
  CHECK(b.left.angle_deg == Approx(a.left.angle_deg).margin(0.3));
  CHECK(b.right.angle_deg == Approx(a.right.angle_deg).margin(0.3));
  CHECK(b.base_y_px == Approx(a.base_y_px).margin(2.0));
  im::ReposeImageOptions roi;
  roi.roi = cv::Rect(20, 100, 1160, 690);
  const auto c = im::measure_repose_image(pile.image, roi, "roi");
  // Where the left line meets the base line, in original pixels (the argmax apex of a rounded,
  // rough top is not a stable position; a fitted line is).
  const auto toe = [](const im::ReposeImageResult& r) { return -r.left.line.intercept / r.left.line.slope; };
  CHECK(toe(c) == Approx(toe(a)).margin(2.0));
  CHECK(c.base_y_px == Approx(a.base_y_px).margin(1.0));
  CHECK(c.left.angle_deg == Approx(a.left.angle_deg).margin(0.3));
}

TEST_CASE("A rendered silhouette is measured directly, to the exact angles of its polygon", "[unit]") {
  // The path a renderer takes: a coverage mask, no photograph.
  cv::Mat mask = cv::Mat::zeros(700, 1000, CV_8UC1);
  const double base = 650.0, apex_x = 480.0, height = 260.0;
  const double tl = std::tan(27.0 * CV_PI / 180), tr = std::tan(33.0 * CV_PI / 180);
  const std::vector<cv::Point> triangle = {{static_cast<int>(std::lround((apex_x - height / tl) * 16)), static_cast<int>(base * 16)},
                                           {static_cast<int>(apex_x * 16), static_cast<int>((base - height) * 16)},
                                           {static_cast<int>(std::lround((apex_x + height / tr) * 16)), static_cast<int>(base * 16)}};
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{triangle}, cv::Scalar(255), cv::LINE_AA, 4);
  const auto r = im::measure_silhouette(mask, {}, "view +X");
  CHECK(r.left.angle_deg == Approx(27.0).margin(0.05));
  CHECK(r.right.angle_deg == Approx(33.0).margin(0.05));
  CHECK(r.base_y_px == Approx(base).margin(1.0));
  CHECK(r.height_px == Approx(height).margin(1.5));
  CHECK_THROWS_WITH(im::measure_silhouette(cv::Mat::zeros(100, 100, CV_8UC1), {}, "view +Y"),
                    Catch::Contains("view +Y") && Catch::Contains("no pile"));
}

TEST_CASE("A large JPEG is decoded at a reduced size and measured in the pixels of the full image", "[unit]") {
  TemporaryFolder dir;
  const auto pile = im::synthetic::make_pile_image(photograph(29.0, 31.0, false, 31));
  cv::Mat large;
  cv::resize(pile.image, large, cv::Size(2401, 1601), 0, 0, cv::INTER_CUBIC);  // odd sizes on purpose
  const auto file = dir.path / "large.jpg";
  im::write_image_atomically(file, large);
  cv::Size original;
  const cv::Mat reduced = im::read_image_reduced(file, 550.0, original);
  CHECK(original == cv::Size(2401, 1601));
  CHECK(reduced.size() == cv::Size(601, 401));  // 1/4, rounded up as libjpeg does
  CHECK(im::read_image_reduced(file, 0.0, original).size() == cv::Size(2401, 1601));
  im::ReposeImageOptions options;
  options.working_max_px = 550.0;
  const auto from_file = im::measure_repose_image_file(file, options);
  const auto in_memory = im::measure_repose_image(im::read_image(file), options, "large");
  CHECK(from_file.image_size == cv::Size(2401, 1601));
  // The base line is a row of the working image, so the two reductions place it to within a
  // working pixel (1 / working_scale = 4.4 px of the full image).
  CHECK(from_file.base_y_px == Approx(in_memory.base_y_px).margin(1.0 / from_file.working_scale + 0.5));
  CHECK(from_file.left.angle_deg == Approx(in_memory.left.angle_deg).margin(0.3));
  CHECK(from_file.right.angle_deg == Approx(in_memory.right.angle_deg).margin(0.3));
  CHECK(from_file.angle_deg() == Approx(30.0).margin(0.5));
}

TEST_CASE("Gray, colour with alpha and 16-bit images give the same angles as the 8-bit colour image", "[unit]") {
  const auto pile = im::synthetic::make_pile_image(photograph(27.0, 29.0, false, 41));
  const auto reference = im::measure_repose_image(pile.image, {}, "bgr");
  cv::Mat gray, bgra, wide;
  cv::cvtColor(pile.image, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(pile.image, bgra, cv::COLOR_BGR2BGRA);
  pile.image.convertTo(wide, CV_16UC3, 257.0);
  for (const auto& [name, image] : {std::pair{"gray", gray}, std::pair{"bgra", bgra}, std::pair{"16-bit", wide}}) {
    INFO(name);
    const auto r = im::measure_repose_image(image, {}, name);
    CHECK(r.left.angle_deg == Approx(reference.left.angle_deg).margin(0.05));
    CHECK(r.right.angle_deg == Approx(reference.right.angle_deg).margin(0.05));
  }
  cv::Mat floating;
  pile.image.convertTo(floating, CV_32FC3);
  CHECK_THROWS_WITH(im::measure_repose_image(floating, {}, "float.exr"),
                    Catch::Contains("float.exr") && Catch::Contains("depth"));
}
