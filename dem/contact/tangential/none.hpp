#pragma once
#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::tangential {

/// Frictionless contacts: no tangential force, no history.
struct NoneTangential {
  static constexpr const char* name = "none";
  void evaluate(const ContactInput&, ContactHistory& history, ContactOutput&) const {
    history.tangential_displacement.setZero();
  }
};

}  // namespace calbench::dem::contact::tangential
