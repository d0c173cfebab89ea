#pragma once
// Reads a stalk-particle recipe (data/particles/<crop>.toml) into dem::particle::StalkTemplate,
// strictly: an unknown key is an error naming its line, with a "did you mean" hint. The file's
// lengths carry the suffix _mm; they are SI (metres) in the template.
#include <string>

#include "dem/particle/stalk.hpp"

namespace calbench::particle {

/// The embedded default, data/particles/cotton_stalk.toml.
inline constexpr const char* default_stalk_template = "particles/cotton_stalk.toml";

/// Parses `text`; `source` names it in errors (a path, or "embedded:particles/cotton_stalk.toml").
dem::particle::StalkTemplate parse_stalk_template(const std::string& text, const std::string& source);

/// A file path, or an embedded path such as "particles/cotton_stalk.toml" when no such file exists.
dem::particle::StalkTemplate load_stalk_template(const std::string& path_or_embedded);

}  // namespace calbench::particle
