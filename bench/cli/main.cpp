// calbench: the command line. Subcommands live in the other files of this folder and register
// themselves (see command.hpp).
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>

#include "bench/cli/command.hpp"
#include "bench/version.hpp"

namespace {

// OpenMP threads waiting at a barrier spin by default (libgomp: up to 300,000 iterations). On a shared
// machine a descheduled partner makes the other spin through its time slices: a quick repose pile on
// 2 threads beside two other jobs cost 130 s CPU and 215 s wall, against 13.6 s and 18.8 s with passive
// waiting and 12.7 s and 38 s on 1 thread (docs/performance.md). libgomp reads its settings when it is
// loaded, before main, so the program starts itself again with OMP_WAIT_POLICY=PASSIVE unless a policy
// or a spin count was given. Not under valgrind, whose tools would not follow the new image.
void wait_passively_unless_told(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::strstr(preload, "vgpreload") != nullptr) return;
  if (setenv("OMP_WAIT_POLICY", "PASSIVE", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not restarted (no /proc): carry on with spinning waits.
}

}  // namespace

int main(int argc, char** argv) {
  wait_passively_unless_told(argv);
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
