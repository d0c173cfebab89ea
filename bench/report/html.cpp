#include "bench/report/html.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bench/io/files.hpp"

namespace calbench::report {

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += alphabet[v >> 6 & 63];
    out += alphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? alphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string data_uri(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  const char* type = ext == ".svg" ? "image/svg+xml" : (ext == ".jpg" || ext == ".jpeg") ? "image/jpeg" : "image/png";
  return std::string("data:") + type + ";base64," + base64(io::read_file(file));
}

std::string number(double value, int significant, bool signed_) {
  if (!std::isfinite(value)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, signed_ ? "%+.*g" : "%.*g", significant, value);
  return buf;
}

std::string fixed(double value, int decimals, bool signed_) {
  if (!std::isfinite(value)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, signed_ ? "%+.*f" : "%.*f", decimals, value);
  return buf;
}

namespace {
std::string cell(const std::string& tag, const std::string& content) {
  if (content.rfind("<td", 0) == 0 || content.rfind("<th", 0) == 0) return content;
  return "<" + tag + ">" + content + "</" + tag + ">";
}
}  // namespace

std::string table(const std::string& caption, const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows, const std::string& css_class) {
  std::string out = "<table" + (css_class.empty() ? std::string() : " class=\"" + css_class + "\"") + ">\n";
  if (!caption.empty()) out += "<caption>" + escape(caption) + "</caption>\n";
  out += "<thead><tr>";
  for (const auto& h : header) out += cell("th", h);
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    out += "<tr>";
    for (const auto& c : row) out += cell("td", c);
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string figure(const std::filesystem::path& image, const std::string& caption, const std::string& css_class) {
  return "<figure" + (css_class.empty() ? std::string() : " class=\"" + css_class + "\"") + "><img src=\"" +
         data_uri(image) + "\" alt=\"" + escape(caption) + "\"><figcaption>" + escape(caption) +
         "</figcaption></figure>\n";
}

}  // namespace calbench::report
