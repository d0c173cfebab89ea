#pragma once
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::cohesion {

/// EDEM linear cohesion: an attraction F = k A proportional to the Hertz contact area
/// A = pi r* delta_n, with k the pair's cohesion_energy_density [J/m^3]. Acts only in contact
/// (no range beyond touching); applied after friction, so it does not raise the Coulomb limit.
struct LinearCohesion {
  static constexpr const char* name = "linear";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    out.normal_force -= in.pair->measured.cohesion_energy_density * M_PI * in.effective_radius * in.overlap;
  }
};

}  // namespace calbench::dem::contact::cohesion
