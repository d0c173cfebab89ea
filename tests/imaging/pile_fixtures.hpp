#pragma once
// Synthetic photographs shared by the imaging tests: a "photograph" with every effect the
// pipeline must survive, at a roughness whose own randomness stays well inside the tolerance.
#include <cstdint>

#include "imaging/synthetic/pile_image.hpp"

namespace calbench::test {

/// Rough sides (discs of 1.5-4.5 px, 0.3-0.9% of the pile's half-width), stalk texture, enclosed
/// gaps, rolled-out toe particles, noise, blur, a 40% fall-off of the light, textured and cluttered
/// background and JPEG at quality 60: everything at once.
inline imaging::synthetic::PileImageSpec photograph(double left_deg, double right_deg, bool light_pile,
                                                    std::uint64_t seed) {
  imaging::synthetic::PileImageSpec s;
  s.left_angle_deg = left_deg;
  s.right_angle_deg = right_deg;
  s.light_pile = light_pile;
  s.seed = seed;
  s.bump_radius_min_px = 1.5;
  s.bump_radius_max_px = 4.5;
  s.bump_spacing_px = 3.0;
  s.interior_stalks = 300;
  s.interior_holes = 20;
  s.toe_particles = 5;
  s.noise_sigma_gray = 8.0;
  s.blur_sigma_px = 1.5;
  s.illumination_gradient = 0.4;
  s.textured_background = true;
  s.clutter = true;
  s.jpeg_quality = 60;
  return s;
}

}  // namespace calbench::test
