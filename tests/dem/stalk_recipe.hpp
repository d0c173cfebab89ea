#pragma once
#include "dem/particle/stalk.hpp"

namespace calbench::dem::test {

// The recipe of data/particles/cotton_stalk.toml, written out here so the dem tests need no
// file format (tests/bench/test_particle_template.cpp checks the file gives the same).
inline particle::StalkTemplate cotton_stalk() {
  using particle::Level;
  particle::StalkTemplate t;
  t.name = "cotton_stalk";
  t.length = 20e-3;
  t.diameter = 10e-3;
  t.density = 326.0;
  Level paper{"paper", "shell_and_core", {1e-3, 1.1e-3, 2e-3, 2e-3, 1.5e-3}, {}};
  Level medium{"medium", "layered_rings", {}, {7, 6, true, 0.6, true}};
  Level coarse{"coarse", "layered_rings", {}, {4, 0, true, 0.5, true}};
  t.levels = {paper, medium, coarse};
  return t;
}

}  // namespace calbench::dem::test
