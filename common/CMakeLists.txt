# Helpers every folder may use: the text of a number, a file written whole or not at all, a declared
# numeric parameter, child processes and folder locks. Header only and including nothing else of
# the project, so that dem/, imaging/, calibration/ and bench/ can share them without a dependency
# between those folders (cmake/layering.rules). Every project library links it
# (cmake/CalbenchTargets.cmake).
add_library(calbench_common INTERFACE)
target_include_directories(calbench_common INTERFACE ${PROJECT_SOURCE_DIR})
