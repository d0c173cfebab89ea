# The virtual lab tests (library) and the `calbench` command line (executable). Each file in cli/
# registers its own subcommands, so the program's sources are compiled into the executable itself
# (a static library would drop the unreferenced registrations).
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bench/version.hpp @ONLY)
calbench_add_library(calbench_bench ${CMAKE_CURRENT_SOURCE_DIR}
  EXCLUDE "/cli/"
  LINK calbench_dem calbench_imaging calbench_calibration calbench_data
       PkgConfig::tomlplusplus nlohmann_json::nlohmann_json SQLite::SQLite3)
target_include_directories(calbench_bench PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)

file(GLOB_RECURSE cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(calbench ${cli_sources})
# The lab tests register themselves from the library (bench/lab/): link all of it.
target_link_libraries(calbench PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,calbench_bench>" CLI11::CLI11
                      nlohmann_json::nlohmann_json PkgConfig::tomlplusplus)
target_include_directories(calbench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
calbench_warnings(calbench)
