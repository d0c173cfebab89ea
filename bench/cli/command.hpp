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

#include "bench/io/files.hpp"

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

// Files are written atomically (bench/io/files.hpp); read errors name the file.
using io::read_file;
using io::write_file_atomically;

}  // namespace calbench::cli
