#pragma once
// How a file in bench/cli/ adds subcommands to `calbench`: define a registrar and one
// `const CommandRegistration` at namespace scope, e.g.
//
//   namespace { void add(CLI::App& root) { auto& rsm = group(root, "rsm", "..."); ... } }
//   const CommandRegistration registration{20, add};
//
// Registrars run in ascending order, so `--help` lists commands in a stable order.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace calbench::cli {

using Registrar = void (*)(CLI::App& root);

struct CommandRegistration {
  CommandRegistration(int order, Registrar registrar);
};

/// Calls every registrar, in order; used once by main.
void register_all(CLI::App& root);

/// The subcommand `name` of `parent`, created with `description` on first use, so that several
/// files can add to one group (e.g. `rsm design`, `rsm analyze`).
CLI::App& group(CLI::App& parent, const std::string& name, const std::string& description);

/// Bad input from the user (file, key, value): main prints it and exits with status 2.
/// Library code throws std::invalid_argument for the same purpose; both are treated alike.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Writes `contents` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees a half-written file and a failed write leaves the old file intact.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// The whole file as a string; throws InputError naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace calbench::cli
