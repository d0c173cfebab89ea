#pragma once
// A table of runs read from CSV: one header row, then one row per run. Lines starting with '#'
// are comments; they are kept (without the '#') because design files carry their factor coding
// there (`# factor NAME low=L high=H`, see calibration/rsm/analysis.hpp). Fields may be quoted
// with '"' (a doubled '"' inside quotes is a literal quote), as in the statsmodels Longley file.
// Cells are kept as text; a column becomes numbers only when asked for, so a text column such as
// `point_type` is fine as long as nobody uses it as a number.
#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace calbench::calibration {

class DataTable {
 public:
  /// Parses CSV text; `source` names the file in every error message. Throws
  /// std::invalid_argument for: no header (empty file or comments only), an empty or repeated
  /// column name, a row whose field count differs from the header's (ragged), an unterminated
  /// quote, and a header without any data row.
  static DataTable parse(std::string_view text, std::string source);
  /// Reads and parses a file; throws std::invalid_argument if it cannot be read.
  static DataTable read(const std::filesystem::path& path);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::vector<std::string>& comments() const { return comments_; }  ///< without the '#'
  const std::vector<int>& comment_lines() const { return comment_lines_; }  ///< their file lines
  std::size_t rows() const { return cells_.size(); }
  int line(std::size_t row) const { return lines_.at(row); }  ///< 1-based line of a row in the file

  bool has_column(const std::string& name) const;
  /// Index of a column; throws std::invalid_argument naming the file, the column and the
  /// columns that exist.
  std::size_t column_index(const std::string& name) const;
  const std::string& cell(std::size_t row, std::size_t column) const { return cells_.at(row).at(column); }
  /// The column as numbers; throws std::invalid_argument naming the file, line, column and the
  /// cell for an empty or non-numeric (or non-finite) cell.
  Eigen::VectorXd numeric_column(const std::string& name) const;
  /// True if every cell of the column reads as a finite number.
  bool is_numeric(std::size_t column) const;

 private:
  std::string source_;
  std::vector<std::string> columns_;
  std::vector<std::string> comments_;
  std::vector<int> comment_lines_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;
};

/// Reads one CSV cell as a finite double, the whole cell (surrounding blanks allowed). False if
/// it is empty, partly numeric ("1.2x"), or inf/nan.
bool parse_number(std::string_view text, double& value);

}  // namespace calbench::calibration
