#pragma once
#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::damping {

/// No dissipation: elastic contacts (restitution 1 whatever the pair table says).
struct NoneDamping {
  static constexpr const char* name = "none";
  void evaluate(const ContactInput&, ContactHistory&, ContactOutput&) const {}
};

}  // namespace calbench::dem::contact::damping
