// The calibration report (bench/report/) on a fixture campaign folder: the paper's own CCD from the
// embedded campaign file, whose design runs are given EDEM's Table 3 values as responses (Liu et
// al., cotton stalk DEM calibration, open access) — so every difference the report prints against
// Tables 3 and 4 and against the coefficients of Table 3's fit must be zero or a rounding of the
// printed digits, which tests that the report lines each of its numbers up with the paper's right.
// One run folder holds the real image pipeline's stages of a synthetic pile photograph (Figure 6),
// one lab folder a real `calbench run restitution --quick`. The HTML is then loaded in headless
// Chromium: every image must decode and nothing may be requested from outside the file.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/gap/measurements.hpp"
#include "bench/gap/where.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/report/chromium.hpp"
#include "bench/report/html.hpp"
#include "bench/report/report.hpp"
#include "calibration/table/data_table.hpp"
#include "imaging/repose_image.hpp"
#include "imaging/synthetic/pile_image.hpp"
#include "tests/support/run_command.hpp"

namespace fs = std::filesystem;
namespace cp = calbench::campaign;
namespace rp = calbench::report;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

/// Table 3 of the paper: coded settings as printed and Y.
struct Table3Row {
  double x1, x2, x3, y;
};
std::vector<Table3Row> table3() {
  const auto src = calbench::paper::paper_file("table3_ccd.csv");
  const auto t = calbench::calibration::DataTable::parse(src.text, src.name);
  std::vector<Table3Row> rows;
  for (std::size_t r = 0; r < t.rows(); ++r)
    rows.push_back({std::stod(t.cell(r, t.column_index("X1"))), std::stod(t.cell(r, t.column_index("X2"))),
                    std::stod(t.cell(r, t.column_index("X3"))), std::stod(t.cell(r, t.column_index("Y")))});
  return rows;
}

double rounded2(double v) { return std::round(v * 100) / 100; }

void finish(cp::Database& db, const cp::RunRow& r, double y, const std::string& folder) {
  db.mark_running(r.run_id, cp::utc_timestamp(), folder, "fixture");
  const nlohmann::json result{{"mean", y}, {"inputs", {{"stalk_density", 326.0}, {"stalk_youngs_modulus", 1.0e7}}}};
  db.mark_finished(r.run_id, "done", y, result.dump(), cp::utc_timestamp(), 0.5, "");
}

/// The fixture campaign folder described at the top of this file.
fs::path fixture_campaign(const fs::path& dir) {
  auto folder = cp::create_campaign_folder("campaigns/cotton_stalk_repose.toml", dir);
  auto paper = table3();
  std::vector<bool> used(paper.size(), false);
  int staged = 0;
  for (const auto& r : folder.db.runs("design")) {
    // The paper prints the axial distance 1.68179 as 1.68; centre rows pair up in order.
    std::size_t k = 0;
    for (; k < paper.size(); ++k)
      if (!used[k] && rounded2(r.coded[0]) == paper[k].x1 && rounded2(r.coded[1]) == paper[k].x2 &&
          rounded2(r.coded[2]) == paper[k].x3)
        break;
    REQUIRE(k < paper.size());
    used[k] = true;
    const std::string run_folder = "runs/run_" + std::to_string(r.run_id);
    if (r.point_type == "center" && staged++ == 0) {
      // What a repose run saves: its rendered view and the pipeline's stages of it.
      calbench::imaging::synthetic::PileImageSpec spec;
      spec.left_angle_deg = 27;
      spec.right_angle_deg = 25;
      const auto image = calbench::imaging::synthetic::make_pile_image(spec).image;
      fs::create_directories(dir / run_folder);
      cv::imwrite((dir / run_folder / "view_plus_x.png").string(), image);
      calbench::imaging::ReposeImageStages stages;
      calbench::imaging::measure_repose_image(image, {}, "fixture", &stages);
      REQUIRE(calbench::imaging::write_stages(stages, dir / run_folder, "view_plus_x").size() == 6);
    }
    finish(folder.db, r, paper[k].y, run_folder);
  }
  // Verification rows at the campaign's optimum, with EDEM's five verification values.
  const auto ca = cp::analyze_campaign(folder);
  folder.db.insert_runs(cp::verification_rows(folder.campaign, ca.optimum.solutions.front().coded));
  const auto paper_data = calbench::paper::load_paper_data();
  const auto rows = folder.db.runs("verification");
  REQUIRE(rows.size() == paper_data.verification_deg.size());
  for (std::size_t i = 0; i < rows.size(); ++i) finish(folder.db, rows[i], paper_data.verification_deg[i], "runs/none");
  return dir;
}

/// A gap diagnosis as `calbench gap diagnose --json` writes it: the where part from the library
/// (bench/gap/where.hpp) for the restitution test, whose simulated restitution is `simulated` (sd
/// 0.02 over 5 drops) against a measurement of 0.52 +- 0.03 (n = 10).
nlohmann::json gap_where(double simulated) {
  const auto measured = calbench::gap::parse_measurements(
      "[restitution.restitution]\nmean = 0.52\nsd = 0.03\nn = 10\n", "fixture.toml", ".");
  const nlohmann::json result{{"test", "restitution"}, {"mean", simulated}, {"sd", 0.02}, {"n", 5},
                              {"standard_error", 0.02 / std::sqrt(5.0)}};
  return calbench::gap::where_json(calbench::gap::locate_gap(measured, {{"restitution", result}}));
}

/// The text of the section with this id (from its <h2> to the next).
std::string section_of(const std::string& html, const std::string& id) {
  const auto start = html.find("<h2 id=\"" + id + "\"");
  if (start == std::string::npos) return {};
  const auto end = html.find("<h2 ", start + 1);
  return html.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

std::vector<double> difference_cells(const std::string& html) {
  std::vector<double> out;
  const std::regex cell("<td class=\"diff\">([^<]*)</td>");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1];
    if (!v.empty() && v != "—") out.push_back(std::stod(v));
  }
  return out;
}

/// Loads a copy of `html` in headless Chromium with a check script that reports every image's
/// natural width, every Content-Security-Policy violation (an attempted load from outside) and
/// every resource the page fetched. The report's own policy stays; only inline script is allowed.
nlohmann::json browser_check(const fs::path& chromium, const fs::path& html, const fs::path& copy) {
  std::string page = calbench::io::read_file(html);
  const std::string policy = rp::content_security_policy;
  const auto at = page.find(policy);
  REQUIRE(at != std::string::npos);
  page.insert(at + policy.size(), "; script-src 'unsafe-inline'");
  const std::string script = R"(<script>
var violations = [];
document.addEventListener('securitypolicyviolation', function (e) { violations.push(e.blockedURI); });
window.addEventListener('load', function () {
  var images = Array.prototype.map.call(document.images, function (i) { return [i.complete, i.naturalWidth]; });
  var resources = performance.getEntriesByType('resource').map(function (e) { return e.name; });
  document.body.setAttribute('data-check', JSON.stringify({images: images, violations: violations, resources: resources}));
});
</script>)";
  const auto head_end = page.find('>', page.find("http-equiv=\"Content-Security-Policy\"")) + 1;
  page.insert(head_end, script);
  calbench::io::write_file_atomically(copy, page);
  const std::string dom = rp::dump_dom(chromium, copy, 4000);
  const auto at_check = dom.find("data-check=\"");
  REQUIRE(at_check != std::string::npos);
  const auto begin = at_check + std::string("data-check=\"").size();
  std::string json = dom.substr(begin, dom.find('"', begin) - begin);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{{"&quot;", "\""}, {"&amp;", "&"}}) {
    for (auto p = json.find(from); p != std::string::npos; p = json.find(from, p + to.size())) json.replace(p, from.size(), to);
  }
  return nlohmann::json::parse(json);
}

}  // namespace

TEST_CASE("A report on a campaign with EDEM's Table 3 as responses shows zero differences to Tables 3 and 4 "
          "and loads in a headless browser with every image shown and nothing fetched",
          "[cli]") {
  TemporaryFolder tmp;
  const auto dir = fixture_campaign(tmp.path / "campaign");
  calbench::lab::LabRunOptions lab;
  lab.out = tmp.path / "lab" / "restitution";
  lab.quick = true;
  lab.show_progress = false;
  calbench::lab::run_lab_test("restitution", lab);

  // A diagnosis with the ranking of bench/gap/diagnose.hpp: an implausible restitution, one effect
  // that explains it significantly, one that does not.
  auto gap = gap_where(0.60);
  gap["ranking"] = {{{"effect", "image_threshold"}, {"stage", "observation"}, {"parameter", "threshold"}, {"unit", "1"},
                     {"value", 0.4}, {"score", 12.5}, {"explains", true}, {"significant", true}, {"confirmed", true},
                     {"gap_before", 20.1}, {"gap_after", 5.6}, {"gap_after_predicted", 5.2}, {"gap_after_se", 1.1},
                     {"observables", {{{"test", "restitution"}, {"observable", "restitution"}, {"z_before", 4.2},
                                       {"z_after", 0.3}}}}},
                    {{"effect", "drop_height"}, {"stage", "procedure"}, {"parameter", "height"}, {"unit", "m"},
                     {"value", 0.6}, {"score", -1.5}, {"explains", false}, {"significant", false}, {"confirmed", false},
                     {"gap_before", 20.1}, {"gap_after", 19.6}, {"gap_after_predicted", 19.6}, {"gap_after_se", 2.0},
                     {"observables", nlohmann::json::array()}}};
  gap["verdict"] = "the gap is explained by image_threshold (significant)";
  gap["gap_before"] = {{"chi2", 20.1}, {"rms_z", 4.48}, {"n", 1}, {"se", 2.0}};
  gap["consistency"] = {{{"parameter", "contact.stalk_steel.restitution"}, {"role", "set"}, {"value", 0.56},
                         {"test", "restitution"}, {"observable", "restitution"}, {"measured", 0.56},
                         {"returned", 0.60}, {"verdict", "inconsistent (|z| 4.20 > 3): the virtual restitution test returns 0.6"}},
                        {{"parameter", "contact.stalk_stalk.static_friction"}, {"role", "calibrated"}, {"value", 0.47},
                         {"test", ""}, {"observable", ""}, {"measured", nullptr}, {"returned", nullptr},
                         {"verdict", "not measured independently (calibrated only)"}}};
  fs::create_directories(dir / "gap");
  calbench::io::write_file_atomically(dir / rp::gap_diagnosis_file, gap.dump(2));

  const auto chromium = rp::find_chromium();
  rp::ReportInputs in;
  in.campaign_dir = dir;
  in.lab_dirs = {lab.out};
  in.html = tmp.path / "out" / "report.html";
  if (chromium) in.pdf = tmp.path / "out" / "report.pdf";
  const auto r = rp::write_report(in);
  CHECK(r.paper_comparable);
  CHECK(r.analysed);
  const std::string html = calbench::io::read_file(r.html);
  for (const char* id : {"inputs", "levels", "design", "anova", "equations", "residuals", "single-factor",
                         "interactions", "imaging", "optimum", "lab", "gap"}) {
    INFO(id);
    CHECK(std::find(r.sections.begin(), r.sections.end(), id) != r.sections.end());
  }
  INFO("notes: " << nlohmann::json(r.notes).dump());
  CHECK(r.notes.empty());

  // Table 3: 20 design points, each beside EDEM's value for the same point, all differences zero.
  const auto design = difference_cells(section_of(html, "design"));
  CHECK(design.size() == 20);
  for (double d : design) CHECK(d == 0.0);
  // Table 4 and the fit statistics: differences within the rounding of the printed digits.
  const auto anova = difference_cells(section_of(html, "anova"));
  CHECK(anova.size() == 14 + 5);
  for (double d : anova) CHECK(std::abs(d) <= 0.005);
  // The same data through the same engine: the coded coefficients are identical.
  const auto coefficients = difference_cells(section_of(html, "equations"));
  CHECK(coefficients.size() == 10);
  for (double d : coefficients) CHECK(std::abs(d) < 1e-9);
  // Reality and the peer are labelled as such; verification against 26.45.
  CHECK_THAT(html, Catch::Contains("26.45 ± 0.57"));
  CHECK_THAT(section_of(html, "optimum"), Catch::Contains("class=\"reality\""));
  CHECK_THAT(section_of(html, "design"), Catch::Contains("class=\"peer\""));
  // Figure 6: the six stages and the rendered view; Figures 8-10 and the lab test's plots.
  CHECK_THAT(section_of(html, "imaging"), Catch::Contains("view_plus_x.c_binarised.png"));
  CHECK(r.images >= 6 + 1 + 1 + 1 + 3 + 1 + 1);
  // The gap section: the verdict as the file states it, the where part with the residual's z, the
  // plot of z, and both ranked effects with the observable the first one moves.
  const std::string gap_html = section_of(html, "gap");
  CHECK_THAT(gap_html, Catch::Contains("Verdict: the gap is explained by image_threshold (significant)"));
  CHECK_THAT(gap_html, Catch::Contains("A significant gap: implausible at I &gt; 3 in restitution"));
  const double z = gap["where"][0]["residuals"][0]["z"].get<double>();
  CHECK(z < -3);  // 0.52 measured against 0.60 simulated
  CHECK_THAT(gap_html, Catch::Contains("<td class=\"bad\">" + rp::fixed(z, 2, true) + "</td>"));
  CHECK_THAT(gap_html, Catch::Contains("IMPLAUSIBLE"));
  // The parameter check as a table, an inconsistent verdict marked.
  CHECK_THAT(gap_html, Catch::Contains("Parameters: what the model uses against what was measured independently"));
  CHECK_THAT(gap_html, Catch::Contains("<td class=\"text bad\">inconsistent (|z| 4.20 &gt; 3)"));
  CHECK_THAT(gap_html, Catch::Contains("not measured independently (calibrated only)"));
  CHECK(fs::exists(r.figures / "gap_residuals.png"));
  CHECK(fs::exists(r.figures / "gap_residuals.gp"));
  // The response surfaces (Figure 10's counterparts) are coloured with viridis, not a rainbow.
  int surfaces = 0;
  for (const auto& e : fs::directory_iterator(r.figures)) {
    const auto name = e.path().filename().string();
    if (name.rfind("contour_", 0) != 0 || e.path().extension() != ".gp") continue;
    INFO(name);
    ++surfaces;
    const std::string gp = calbench::io::read_file(e.path());
    CHECK_THAT(gp, Catch::Contains("set palette defined (0 '#440154'") && Catch::Contains("9 '#fde725')"));
    CHECK_THAT(gp, !Catch::Contains("palette rgb"));
  }
  CHECK(surfaces == 3);  // one per pair of the three factors
  CHECK_THAT(gap_html, Catch::Contains("image_threshold") && Catch::Contains("drop_height"));
  CHECK_THAT(gap_html, Catch::Contains("restitution.restitution +4.20 → +0.30"));
  CHECK_THAT(gap_html, Catch::Contains("χ² 20.1 ± 2 over 1 observables, rms z 4.48"));
  CHECK(gap_html.find("<img") != std::string::npos);

  // Self-contained: no script, no outside reference in any src, href or url().
  CHECK(html.find("<script") == std::string::npos);
  CHECK(html.find("url(") == std::string::npos);
  CHECK(html.find("@import") == std::string::npos);
  // (Scanned by hand: std::regex recurses per character, and a data: URI is hundreds of kB.)
  int references = 0;
  for (const std::string attribute : {"src=\"", "href=\""})
    for (auto p = html.find(attribute); p != std::string::npos; p = html.find(attribute, p + 1)) {
      const std::string target = html.substr(p + attribute.size(), 40);
      INFO(target);
      CHECK((target.rfind("data:image/", 0) == 0 || target.rfind("#", 0) == 0));
      ++references;
    }
  CHECK(references >= r.images);
  CHECK_THAT(html, Catch::Contains("http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'"));

  if (!chromium) {
    WARN("chromium is not installed: the report was not loaded in a browser and no PDF was printed "
         "(Debian package `chromium`)");
    CHECK_FALSE(r.pdf_skipped.empty());
    return;
  }
  const auto check = browser_check(*chromium, r.html, tmp.path / "out" / "check.html");
  INFO(check.dump());
  CHECK(check["images"].size() == static_cast<std::size_t>(r.images));
  for (const auto& image : check["images"]) {
    CHECK(image[0] == true);
    CHECK(image[1].get<int>() > 0);
  }
  CHECK(check["violations"].empty());
  for (const auto& resource : check["resources"]) CHECK(resource.get<std::string>().rfind("data:", 0) == 0);
  REQUIRE(r.pdf);
  const std::string pdf = calbench::io::read_file(*r.pdf);
  CHECK(pdf.rfind("%PDF-", 0) == 0);
  CHECK(pdf.size() > 50000);
}

TEST_CASE("The browser check of the report finds an outside image and an image that does not decode", "[cli]") {
  const auto chromium = rp::find_chromium();
  if (!chromium) {
    WARN("chromium is not installed: the browser check was not exercised");
    return;
  }
  TemporaryFolder tmp;
  // A page with the report's policy, one outside image and one data: image that is not a PNG.
  const std::string page = std::string("<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" "
                                       "content=\"") + rp::content_security_policy +
                           "\"></head><body><img src=\"http://calbench.invalid/pile.png\">"
                           "<img src=\"data:image/png;base64," + rp::base64("not a png") + "\"></body></html>";
  calbench::io::write_file_atomically(tmp.path / "bad.html", page);
  const auto check = browser_check(*chromium, tmp.path / "bad.html", tmp.path / "check.html");
  INFO(check.dump());
  REQUIRE(check["images"].size() == 2);
  CHECK(check["images"][0][1].get<int>() == 0);
  CHECK(check["images"][1][1].get<int>() == 0);
  REQUIRE(check["violations"].size() == 1);
  CHECK(check["violations"][0].get<std::string>().find("calbench.invalid") != std::string::npos);
}

TEST_CASE("Base64 of the report's data URIs follows RFC 4648's test vectors", "[unit]") {
  CHECK(rp::base64("") == "");
  CHECK(rp::base64("f") == "Zg==");
  CHECK(rp::base64("fo") == "Zm8=");
  CHECK(rp::base64("foo") == "Zm9v");
  CHECK(rp::base64("foob") == "Zm9vYg==");
  CHECK(rp::base64("fooba") == "Zm9vYmE=");
  CHECK(rp::base64("foobar") == "Zm9vYmFy");
  CHECK(rp::base64(std::string("\xff\x00\xfe", 3)) == "/wD+");
}

TEST_CASE("calbench report writes the HTML, skips the PDF with a reason when Chromium is missing, and fails "
          "only when --pdf asked for it",
          "[cli]") {
  TemporaryFolder tmp;
  const auto dir = fixture_campaign(tmp.path / "campaign");
  const auto plain = run_calbench("report \"" + dir.string() + "\" --out \"" + (tmp.path / "a.html").string() +
                                  "\" --no-pdf --json");
  INFO(plain.err);
  REQUIRE(plain.status == 0);
  const auto j = nlohmann::json::parse(plain.out);
  CHECK(j["html"] == (tmp.path / "a.html").string());
  CHECK(j["pdf"].is_null());
  CHECK(j["pdf_skipped"] == "");
  CHECK(j["paper_comparable"] == true);
  CHECK(fs::exists(tmp.path / "a.html"));
  CHECK(fs::exists(tmp.path / "a_figures" / "normal_plot.gp"));

  // Without a browser (CALBENCH_CHROMIUM set empty): the default PDF is skipped with the reason...
  const std::string exe = CALBENCH_EXE;
  auto shell = [&](const std::string& args) {
    const std::string command = "CALBENCH_CHROMIUM= \"" + exe + "\" " + args + " 2>&1";
    std::string out;
    FILE* p = ::popen(command.c_str(), "r");
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = ::pclose(p);
    return std::make_pair(WEXITSTATUS(status), out);
  };
  const auto [status_default, out_default] =
      shell("report \"" + dir.string() + "\" --out \"" + (tmp.path / "b.html").string() + "\"");
  INFO(out_default);
  CHECK(status_default == 0);
  CHECK_THAT(out_default, Catch::Contains("PDF skipped: no headless browser found"));
  CHECK(fs::exists(tmp.path / "b.html"));
  CHECK_FALSE(fs::exists(tmp.path / "b.pdf"));
  // ...and an explicit --pdf is an error naming it, after the HTML is written.
  const auto [status_pdf, out_pdf] = shell("report \"" + dir.string() + "\" --out \"" + (tmp.path / "c.html").string() +
                                           "\" --pdf \"" + (tmp.path / "c.pdf").string() + "\"");
  INFO(out_pdf);
  CHECK(status_pdf == 2);
  CHECK_THAT(out_pdf, Catch::Contains("c.pdf"));
  CHECK(fs::exists(tmp.path / "c.html"));

  const auto not_campaign = run_calbench("report \"" + tmp.path.string() + "\" --no-pdf");
  CHECK(not_campaign.status == 2);
  CHECK_THAT(not_campaign.err, Catch::Contains("not a campaign folder"));
}

TEST_CASE("The report's gap section says how to make a diagnosis when there is none, states \"no significant gap\" "
          "plainly, and leaves out the ranking a diagnosis does not have",
          "[cli]") {
  TemporaryFolder tmp;
  const auto dir = fixture_campaign(tmp.path / "campaign");
  rp::ReportInputs in;
  in.campaign_dir = dir;
  in.html = tmp.path / "none.html";
  const auto none = rp::write_report(in);
  CHECK(std::find(none.sections.begin(), none.sections.end(), "gap") != none.sections.end());
  const std::string none_html = section_of(calbench::io::read_file(none.html), "gap");
  CHECK_THAT(none_html, Catch::Contains("No gap diagnosis") && Catch::Contains("calbench gap diagnose") &&
                            Catch::Contains((dir / rp::gap_diagnosis_file).string()));
  REQUIRE(none.notes.size() == 1);
  CHECK_THAT(none.notes[0], Catch::Contains("calbench gap diagnose"));

  // The where part only (no ranking, no verdict key), the simulation within the measurement's
  // uncertainty: the verdict is stated from the implausibilities, and the ranking is said to be absent.
  const auto where = gap_where(0.525);
  REQUIRE(where["where"][0]["implausible"] == false);
  const fs::path file = tmp.path / "elsewhere" / "diagnosis.json";
  fs::create_directories(file.parent_path());
  calbench::io::write_file_atomically(file, where.dump(2));
  in.html = tmp.path / "consistent.html";
  in.gap = file;
  const auto consistent = rp::write_report(in);
  INFO("notes: " << nlohmann::json(consistent.notes).dump());
  CHECK(consistent.notes.empty());
  CHECK(consistent.images == none.images + 1);  // the plot of z
  const std::string html = section_of(calbench::io::read_file(consistent.html), "gap");
  CHECK_THAT(html, Catch::Contains("Verdict: No significant gap: no test&#39;s implausibility exceeds 3"));
  CHECK_THAT(html, Catch::Contains(file.string()));
  CHECK_THAT(html, Catch::Contains("consistent"));
  CHECK_THAT(html, Catch::Contains("not in this diagnosis file"));
  CHECK(html.find("IMPLAUSIBLE") == std::string::npos);
  CHECK(html.find("Which effect: candidate effects ranked") == std::string::npos);
}
