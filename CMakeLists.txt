cmake_minimum_required(VERSION 3.25)
project(calbench VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Virtual lab bench for calibrating DEM models of agricultural bulk materials")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CALBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CALBENCH_BUILD_TESTS "Build the Catch2 test suite" ON)

include(cmake/CalbenchDependencies.cmake)
include(cmake/CalbenchTargets.cmake)

add_subdirectory(common)
add_subdirectory(data)
add_subdirectory(dem)
add_subdirectory(imaging)
add_subdirectory(calibration)
add_subdirectory(bench)
include(cmake/CalbenchMPI.cmake)

# Which folder may include which (cmake/layering.rules); the test suite runs the same check.
add_custom_target(check_layering
  COMMAND sh ${PROJECT_SOURCE_DIR}/cmake/check_layering.sh ${PROJECT_SOURCE_DIR}
  COMMENT "Checking the #include lines against cmake/layering.rules" VERBATIM)

if(CALBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
