#pragma once
#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// No rolling resistance: a sphere rolls on a flat for ever.
struct NoneRolling {
  static constexpr const char* name = "none";
  void evaluate(const ContactInput&, ContactHistory& history, ContactOutput&) const {
    history.rolling_spring_torque.setZero();
  }
};

}  // namespace calbench::dem::contact::rolling
