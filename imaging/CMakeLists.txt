# Pile images, photographed or rendered: never sees dem/. imaging/bench/ holds programs, not
# library code.
calbench_add_library(calbench_imaging ${CMAKE_CURRENT_SOURCE_DIR}
  EXCLUDE "/bench/"
  LINK opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d Eigen3::Eigen PkgConfig::tomlplusplus)

# Times the pipeline on a synthetic 24 MP photograph: `calbench_imaging_benchmark [WIDTH HEIGHT]`.
add_executable(calbench_imaging_benchmark bench/repose_image_benchmark.cpp)
target_link_libraries(calbench_imaging_benchmark PRIVATE calbench_imaging)
calbench_warnings(calbench_imaging_benchmark)
