#pragma once
// The few pieces of HTML the calibration report is built from. The report is one self-contained
// file: images are data: URIs (RFC 2397, base64 of RFC 4648 section 4), the style sheet is inline,
// and a Content-Security-Policy meta forbids every load from outside the file, so a reader's
// browser fetches nothing and the file can be mailed or archived as it is.
#include <filesystem>
#include <string>
#include <vector>

namespace calbench::report {

/// Text with &, <, >, " and ' escaped, for element content and attribute values.
std::string escape(const std::string& text);

/// Base64 (RFC 4648 section 4, with '=' padding).
std::string base64(const std::string& bytes);

/// A data: URI of a file's bytes, its media type from the extension (.png, .svg, .jpg).
/// Throws std::invalid_argument naming the file if it cannot be read.
std::string data_uri(const std::filesystem::path& file);

/// The policy the report's <meta http-equiv="Content-Security-Policy"> carries: nothing may be
/// loaded except data: images and the inline style sheet; no script runs.
inline constexpr const char* content_security_policy =
    "default-src 'none'; img-src data:; style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'";

/// A number as %.*g, or "—" for NaN; `signed_` prefixes + to positive values (for differences).
std::string number(double value, int significant = 4, bool signed_ = false);
/// A number with a fixed number of decimals, or "—" for NaN.
std::string fixed(double value, int decimals, bool signed_ = false);

/// One HTML table: a header row and body rows whose cells are HTML already (escape text first).
/// `caption` is text. Cells starting with "<td" or "<th" are taken as whole cells.
std::string table(const std::string& caption, const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows, const std::string& css_class = {});

/// A <figure> with an embedded image and a caption (text).
std::string figure(const std::filesystem::path& image, const std::string& caption, const std::string& css_class = {});

}  // namespace calbench::report
