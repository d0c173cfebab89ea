#include "calibration/table/data_table.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits one CSV record. Blanks around an unquoted field are dropped; a quoted field keeps its
// content verbatim and may contain commas and doubled quotes.
std::vector<std::string> split_record(std::string_view line, const std::string& where) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed) throw std::invalid_argument(where + ": unterminated quoted field");
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',')
        throw std::invalid_argument(where + ": unexpected text after the closing quote of field " +
                                    std::to_string(fields.size() + 1));
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      field = std::string(trim(line.substr(i, end - i)));
      i = end;
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return fields;
}

}  // namespace

bool parse_number(std::string_view text, double& value) {
  text = trim(text);
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(value);
}

DataTable DataTable::parse(std::string_view text, std::string source) {
  DataTable t;
  t.source_ = std::move(source);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark from spreadsheet exports
  std::size_t pos = 0;
  int line_number = 0;
  bool have_header = false;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view stripped = trim(line);
    if (stripped.empty()) {
      if (end == text.size()) break;
      continue;
    }
    if (stripped.front() == '#') {
      t.comments_.emplace_back(stripped.substr(1));
      t.comment_lines_.push_back(line_number);
      continue;
    }
    const std::string where = t.source_ + ":" + std::to_string(line_number);
    auto fields = split_record(line, where);
    if (!have_header) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty())
          throw std::invalid_argument(where + ": column " + std::to_string(c + 1) + " of the header has no name");
        for (std::size_t d = 0; d < c; ++d)
          if (fields[d] == fields[c])
            throw std::invalid_argument(where + ": column name '" + fields[c] + "' appears twice in the header");
      }
      t.columns_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.columns_.size())
      throw std::invalid_argument(where + ": row has " + std::to_string(fields.size()) + " fields, expected " +
                                  std::to_string(t.columns_.size()) + " as in the header (" +
                                  std::to_string(t.columns_.size()) + " columns)");
    t.cells_.push_back(std::move(fields));
    t.lines_.push_back(line_number);
    if (end == text.size()) break;
  }
  if (!have_header)
    throw std::invalid_argument(t.source_ + ": empty file: expected a header row of column names");
  if (t.cells_.empty())
    throw std::invalid_argument(t.source_ + ": no data rows after the header");
  return t;
}

DataTable DataTable::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path.string() + "': no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path.string());
}

bool DataTable::has_column(const std::string& name) const {
  return std::find(columns_.begin(), columns_.end(), name) != columns_.end();
}

std::size_t DataTable::column_index(const std::string& name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) {
    std::string known;
    for (const auto& c : columns_) known += (known.empty() ? "" : ", ") + c;
    throw std::invalid_argument(source_ + ": no column '" + name + "'; the columns are " + known);
  }
  return static_cast<std::size_t>(it - columns_.begin());
}

Eigen::VectorXd DataTable::numeric_column(const std::string& name) const {
  const std::size_t c = column_index(name);
  Eigen::VectorXd v(static_cast<Eigen::Index>(rows()));
  for (std::size_t r = 0; r < rows(); ++r) {
    double x = 0;
    if (!parse_number(cells_[r][c], x))
      throw std::invalid_argument(source_ + ":" + std::to_string(lines_[r]) + ": column '" + name + "': " +
                                  (trim(cells_[r][c]).empty() ? std::string("empty cell")
                                                              : "'" + cells_[r][c] + "' is not a number") +
                                  ", expected a finite number");
    v(static_cast<Eigen::Index>(r)) = x;
  }
  return v;
}

bool DataTable::is_numeric(std::size_t column) const {
  double x = 0;
  for (const auto& row : cells_)
    if (!parse_number(row.at(column), x)) return false;
  return true;
}

}  // namespace calbench::calibration
