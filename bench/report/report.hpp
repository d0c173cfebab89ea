#pragma once
// The calibration report: one self-contained HTML file (and a PDF printed from it) that lays a
// campaign's results beside the paper's, section by section as the paper has them: the inputs
// (Table 1), the levels (Table 2), the design and its responses (Table 3), the ANOVA (Table 4),
// the equations (eq. (10)), the normal plot of residuals (Figure 8), the single-factor curves
// (Figure 9), the interaction contours (Figure 10), the image-processing stages of one pile
// (Figure 6) with rendered piles, the optimum (eq. (11)) and the verification runs (section 3.2);
// then beyond the paper, the sim-to-real gap: where the measurements depart from the
// simulations (standardised residuals, per-test implausibility, a plot of z) and, when the
// diagnosis file has them, the candidate effects ranked and the verdict ("no significant gap"
// included), read from CAMPAIGN_DIR/gap/diagnosis.json, the JSON of `calbench gap diagnose
// MEASUREMENTS --results LAB_DIR --campaign CAMPAIGN_DIR --json` (`calbench reproduce` writes it).
// Source of every paper number: Liu et al., "Calibration and Test of Contact Parameters between
// Chopped Cotton Stalks Using Response Surface Methodology" (open access), through data/cotton_stalk.
//
// Three kinds of number, always labelled: calbench's own (this campaign), the peer simulation
// (EDEM, the paper's Table 3, Table 4, eq. (10) and verification runs) and reality (the physical
// measurements of data/cotton_stalk/measurements.toml, e.g. 26.45 +- 0.57 deg). Differences are
// printed as differences (calbench - other), never adjusted. Paper columns appear only when the
// campaign's factors are Table 2's (same count and ranges); otherwise the report says why not.
//
// Plots are drawn by gnuplot through the lab tests' helper (lab::RunContext::plot); their data and
// scripts stay in the figures folder beside the HTML, so each can be redrawn.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace calbench::report {

/// Where the report reads the gap diagnosis, relative to the campaign folder.
inline constexpr const char* gap_diagnosis_file = "gap/diagnosis.json";

struct ReportInputs {
  std::filesystem::path campaign_dir;
  std::vector<std::filesystem::path> lab_dirs;  ///< result folders of `calbench run NAME`
  std::filesystem::path html;                   ///< empty: CAMPAIGN_DIR/report.html
  std::optional<std::filesystem::path> pdf;     ///< none: no PDF
  bool pdf_required = false;  ///< a PDF that cannot be made is an error (else a note)
  std::string paper_data;     ///< folder of edited copies of data/cotton_stalk; empty: embedded
  std::string title;          ///< empty: "Calibration report: CAMPAIGN"
  std::filesystem::path gap;  ///< the gap diagnosis JSON; empty: CAMPAIGN_DIR/gap_diagnosis_file
};

struct ReportOutcome {
  std::filesystem::path html;
  std::filesystem::path figures;         ///< the plots' data, scripts and PNGs
  std::optional<std::filesystem::path> pdf;  ///< written
  std::string pdf_skipped;               ///< why there is no PDF (empty if there is one or none was asked)
  bool paper_comparable = false;         ///< the campaign's factors are Table 2's
  bool analysed = false;                 ///< enough runs for the model
  int images = 0;                        ///< <img> elements embedded
  std::uintmax_t bytes = 0;              ///< of the HTML
  std::vector<std::string> sections;     ///< ids of the sections written, in order
  std::vector<std::string> notes;        ///< what could not be shown, and why
};

/// Writes the report. Throws std::invalid_argument for a folder that is not a campaign folder, a
/// lab folder without result.json, or (with pdf_required) a PDF that could not be made.
ReportOutcome write_report(const ReportInputs& inputs);

}  // namespace calbench::report
