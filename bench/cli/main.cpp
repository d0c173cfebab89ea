// calbench: the command line. Subcommands live in the other files of this folder and register
// themselves (see command.hpp).
#include <iostream>

#include "bench/cli/command.hpp"
#include "bench/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"calbench: a virtual lab bench for calibrating DEM models of agricultural bulk materials.\n"
               "The first material is chopped cotton stalk; its data are embedded (see `calbench reproduce`)."};
  app.set_version_flag("--version", calbench::version);
  app.require_subcommand(1);
  app.get_formatter()->column_width(34);
  try {
    calbench::cli::register_all(app);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::invalid_argument& e) {
    std::cerr << "calbench: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "calbench: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
