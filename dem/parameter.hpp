#pragma once
// The DEM core's declared parameters (materials, pairs, bonds) use the project's one ParameterSpec.
#include "common/parameter.hpp"

namespace calbench::dem {

using common::ParameterSpec;
using common::unbounded;

}  // namespace calbench::dem
