// The compression test's observables for the gap diagnosis (bench/gap/observables.cpp): the
// committed test (data/lab/compression.toml; Liu et al., cotton stalk DEM calibration, open access,
// section 2.3.2, eq. 6) run at --quick, and every compression observable read from its result.json.
#include <catch2/catch.hpp>

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "bench/gap/observables.hpp"
#include "tests/support/run_command.hpp"

using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

TEST_CASE("Every compression observable is read from a quick run's result.json, the curve's shape among them",
          "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run compression --quick --json --threads 1 --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto result = nlohmann::json::parse(r.out);
  std::map<std::string, calbench::gap::SimulatedObservable> by_name;
  for (const auto& o : calbench::gap::simulated_observables(result)) {
    INFO(o.spec->name << ": " << o.missing);
    CHECK(o.spec->read != nullptr);
    REQUIRE(o.value.has_value());
    CHECK(o.value->n == 2);  // the quick test's repeats
    by_name[o.spec->name] = o;
  }
  for (const char* name : {"youngs_modulus", "poisson_ratio", "force_displacement_exponent", "secant_to_tangent_modulus"})
    CHECK(by_name.count(name) == 1);
  // The bonded stalk is a linear spring network in series with the Hertzian contacts of its end
  // spheres on the plates, whose compliance falls as the force grows: F(dl) stiffens, with an
  // exponent between a spring's 1 and a Hertz contact's 3/2 (a face seating as it tilts adds to it).
  // Measured (seed 1, quick): 1.39 and 1.45, the 0.1 mm loading being mostly the end contacts'.
  const double n = by_name.at("force_displacement_exponent").value->value;
  CHECK(n > 1.0);
  CHECK(n < 1.5);
  // A stiffening curve's secant at the end lies below its tangent over the upper window; for a
  // pure power law the ratio is 1/n, at least 2/3 (measured: 0.78 and 0.80).
  const double ratio = by_name.at("secant_to_tangent_modulus").value->value;
  CHECK(ratio < 1.0);
  CHECK(ratio > 2.0 / 3.0 - 0.05);
}
