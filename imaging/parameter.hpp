#pragma once
// The image pipeline's numeric options use the project's one ParameterSpec (common/ is below every
// folder, so imaging/ shares it without including dem/).
#include "common/parameter.hpp"

namespace calbench::imaging {

using common::ParameterSpec;

}  // namespace calbench::imaging
