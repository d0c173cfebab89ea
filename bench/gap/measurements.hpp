#pragma once
// A measurement file: what the physical lab tests gave, per test and observable (the names of
// bench/gap/observables.hpp), in TOML with any curve as a CSV beside it. The paper's own
// measurements are the first such file (data/gap/cotton_stalk_measurements.toml); `calbench gap
// synth` writes others. The format:
//
//   material = "cotton_stalk"              # optional, free text
//   description = "..."                    # optional, free text
//
//   [repose.angle]                         # [TEST.OBSERVABLE], both from the catalogue
//   mean = 26.45                           # required (or `paper`)
//   sd = 0.57                              # optional: sd of one physical repeat, same unit
//   n = 20                                 # optional: repeats behind the mean (needs sd to be useful);
//                                          # the se sd/sqrt(n) then has n - 1 degrees of freedom
//   unit = "deg"                           # optional; if given it must be the catalogue's unit
//   source = "Liu et al., 2.4.1"           # optional, free text
//
//   [rolling.rolling_friction]             # a fitted quantity: its fit's standard error instead
//   mean = 0.16                            # of sd/n, and (optional) the degrees of freedom of that
//   standard_error = 0.004                 # se (n - 2 for a straight line through n points)
//   dof = 14
//
//   [incline.static_friction]
//   paper = "stalk_steel_static_friction"  # instead of mean/sd/n: that entry of the paper's
//                                          # data/cotton_stalk/measurements.toml (one source per number)
//
//   [repose.profile]                       # a curve observable: a CSV beside this file
//   csv = "pile_profile.csv"               # header radius_m,height_m; optional third column sd_m
//
// Reading is strict (bench/config/strict_toml.hpp): an unknown test, observable or key is an error
// naming FILE:LINE and the key, with a "did you mean" hint.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace calbench::gap {

/// One measured observable.
struct Measurement {
  std::string test, observable, unit;
  double mean = 0.0;
  std::optional<double> sd;  ///< of one repeat
  std::optional<int> n;      ///< repeats behind the mean
  std::string source;        ///< free text (citation)
  std::string where;         ///< FILE:LINE of its table, for messages
  std::optional<double> se;  ///< `standard_error` given directly (a fitted quantity), instead of sd / sqrt(n)
  std::optional<double> se_dof;  ///< `dof` given with it
  /// The uncertainty of the mean: `standard_error` if given, else sd / sqrt(n) (sd alone when n
  /// is not given: one repeat); nullopt without either.
  std::optional<double> standard_error() const;
  /// Degrees of freedom of standard_error(): `dof` if given, n - 1 for sd over n >= 2 repeats;
  /// nullopt when unknown (the se is then taken as exact, as for an sd from elsewhere).
  std::optional<double> degrees_of_freedom() const;
};

/// A measured curve (a CSV of x, y and optionally the sd of y).
struct MeasuredCurve {
  std::string test, observable;
  std::string csv;  ///< as written in the file (relative to it)
  std::vector<double> x, y, sd;  ///< sd empty when the CSV has no third column
  std::string source, where;
};

struct MeasurementSet {
  std::string source;  ///< the file it was read from
  std::string material, description;
  std::vector<Measurement> measurements;
  std::vector<MeasuredCurve> curves;
  const Measurement* find(const std::string& test, const std::string& observable) const;
};

/// Reads a measurement file; CSVs are looked up beside it.
MeasurementSet read_measurements(const std::filesystem::path& file);
/// Reads from text; `source` names it in errors, `folder` is where its CSVs are.
MeasurementSet parse_measurements(const std::string& text, const std::string& source,
                                  const std::filesystem::path& folder);
/// The paper's measurement file, embedded (data/gap/cotton_stalk_measurements.toml).
MeasurementSet paper_measurements();

/// The TOML text of `set` (scalar measurements only; curves are written as their `csv` key, the
/// CSV itself is the caller's), preceded by `header` (each line prefixed with "# ").
std::string format_measurements(const MeasurementSet& set, const std::string& header);

}  // namespace calbench::gap
