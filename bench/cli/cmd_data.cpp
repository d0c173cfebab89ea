// `calbench data list|show|export`: the embedded default data, for reading or for editing a copy.
#include <iostream>

#include "bench/cli/command.hpp"
#include "data/embedded.hpp"

namespace calbench::cli {
namespace {

void add(CLI::App& root) {
  auto& data = group(root, "data", "The embedded default data (the paper's tables and measurements)");

  auto* list = data.add_subcommand("list", "List the embedded data files");
  list->callback([] {
    for (const auto& p : calbench::data::embedded_paths()) std::cout << p << '\n';
  });

  auto* show = data.add_subcommand("show", "Print one embedded data file");
  static std::string path;
  show->add_option("PATH", path, "Path relative to data/, e.g. cotton_stalk/table3_ccd.csv")->required();
  show->callback([] {
    auto f = calbench::data::embedded_file(path);
    if (!f) throw InputError("no embedded data file '" + path + "' (see `calbench data list`)");
    std::cout << *f;
  });

  auto* exp = data.add_subcommand("export", "Write the embedded data files into a folder, to edit a copy");
  static std::string dir;
  exp->add_option("DIR", dir, "Folder to write into (created if missing)")->required();
  exp->callback([] {
    for (const auto& p : calbench::data::embedded_paths())
      write_file_atomically(std::filesystem::path(dir) / p, std::string(*calbench::data::embedded_file(p)));
    std::cout << "wrote " << calbench::data::embedded_paths().size() << " files to " << dir << '\n';
  });
}

const CommandRegistration registration{90, add};

}  // namespace
}  // namespace calbench::cli
