#pragma once
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::normal {

/// Hertz elastic normal force F_n = 4/3 E* sqrt(r*) delta_n^(3/2) and its tangent stiffness
/// S_n = dF_n/d delta_n = 2 E* sqrt(r* delta_n) [Paper 000, eq. 1, 2 and 4; Hertz 1882].
/// Valid for small overlaps of elastic spheres (delta_n << r*), frictionless, quasi-static.
struct HertzNormal {
  static constexpr const char* name = "hertz";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double e_star = in.pair->effective_youngs_modulus;
    const double root = in.contact_radius;
    out.normal_stiffness = 2.0 * e_star * root;
    out.elastic_normal_force = (4.0 / 3.0) * e_star * root * in.overlap;
    out.normal_force += out.elastic_normal_force;
  }
};

}  // namespace calbench::dem::contact::normal
