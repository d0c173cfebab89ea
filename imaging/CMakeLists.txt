# Pile images, photographed or rendered: never sees dem/.
calbench_add_library(calbench_imaging ${CMAKE_CURRENT_SOURCE_DIR}
  LINK opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen)
