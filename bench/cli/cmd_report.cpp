// `calbench report CAMPAIGN_DIR`: the calibration report of a campaign folder, one self-contained
// HTML file beside the paper's tables and figures (bench/report/report.hpp), and a PDF of it
// printed by headless Chromium.
//
// --json keys (a public interface): html, figures (folder of the plots' data and scripts), pdf
// (path, or null), pdf_skipped (why there is no PDF; "" if there is one or none was asked),
// paper_comparable, analysed, images, bytes, sections, notes.
#include <iostream>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/report/report.hpp"

namespace calbench::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string campaign;
  std::string out;
  std::string pdf;
  bool no_pdf = false;
  std::vector<std::string> labs;
  std::string data;
  bool json = false;
};

nlohmann::json outcome_json(const report::ReportOutcome& o) {
  return {{"html", o.html.string()},
          {"figures", o.figures.string()},
          {"pdf", o.pdf ? nlohmann::json(o.pdf->string()) : nlohmann::json(nullptr)},
          {"pdf_skipped", o.pdf_skipped},
          {"paper_comparable", o.paper_comparable},
          {"analysed", o.analysed},
          {"images", o.images},
          {"bytes", o.bytes},
          {"sections", o.sections},
          {"notes", o.notes}};
}

void run(const Options& o) {
  report::ReportInputs in;
  in.campaign_dir = o.campaign;
  for (const auto& l : o.labs) in.lab_dirs.emplace_back(l);
  in.html = o.out.empty() ? fs::path(o.campaign) / "report.html" : fs::path(o.out);
  if (!o.pdf.empty()) {
    in.pdf = fs::path(o.pdf);
    in.pdf_required = true;
  } else if (!o.no_pdf) {
    in.pdf = fs::path(in.html).replace_extension(".pdf");
  }
  in.paper_data = o.data;
  const auto r = report::write_report(in);
  if (o.json) {
    std::cout << outcome_json(r).dump(2) << '\n';
    return;
  }
  std::cout << "wrote " << r.html.string() << " (" << r.bytes / 1024 << " KiB, " << r.images << " images";
  if (!r.paper_comparable) std::cout << "; not comparable with the paper's design";
  std::cout << ")\n";
  if (r.pdf)
    std::cout << "wrote " << r.pdf->string() << '\n';
  else if (in.pdf)
    std::cout << "PDF skipped: " << r.pdf_skipped << '\n';
  for (const auto& n : r.notes) std::cout << "  note: " << n << '\n';
}

void add(CLI::App& root) {
  static Options o;
  auto* cmd = root.add_subcommand("report", "The calibration report of a campaign folder (HTML and PDF)");
  cmd->add_option("CAMPAIGN_DIR", o.campaign, "A campaign folder (`calbench campaign run`)")->required();
  cmd->add_option("--out", o.out, "The HTML file (default: CAMPAIGN_DIR/report.html)");
  auto* pdf = cmd->add_option("--pdf", o.pdf, "The PDF file; an error if it cannot be made (default: the HTML's "
                                              "name with .pdf, skipped with a note if Chromium is missing)");
  cmd->add_flag("--no-pdf", o.no_pdf, "No PDF")->excludes(pdf);
  cmd->add_option("--lab", o.labs, "A result folder of `calbench run NAME` for the single-particle section "
                                   "(repeatable)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--data", o.data, "Folder with edited copies of data/cotton_stalk (default: embedded)");
  cmd->add_flag("--json", o.json, "Print a JSON summary");
  cmd->footer("The HTML is self-contained: images as data: URIs, style inline, a Content-Security-Policy that "
              "forbids every outside load. Plots (gnuplot) keep their data and scripts in <html stem>_figures/. "
              "The PDF is printed by headless Chromium (Debian package `chromium`).");
  cmd->callback([] { run(o); });
}

const CommandRegistration registration{47, add};

}  // namespace
}  // namespace calbench::cli
