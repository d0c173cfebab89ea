#pragma once
#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::normal {

/// No normal force: bodies pass through each other. The neutral element of the normal axis.
struct NoneNormal {
  static constexpr const char* name = "none";
  void evaluate(const ContactInput&, ContactHistory&, ContactOutput&) const {}
};

}  // namespace calbench::dem::contact::normal
