#pragma once
#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::cohesion {

/// No cohesion: dry, non-adhesive material (the paper's cotton stalk, section 2.2).
struct NoneCohesion {
  static constexpr const char* name = "none";
  void evaluate(const ContactInput&, ContactHistory&, ContactOutput&) const {}
};

}  // namespace calbench::dem::contact::cohesion
