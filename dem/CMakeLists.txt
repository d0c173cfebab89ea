# The DEM core knows no file format and no other folder of the project: it links only common/
# (calbench_add_library adds it), Eigen and OpenMP.
# Scenario files are read in bench/, which builds dem objects from them.
calbench_add_library(calbench_dem ${CMAKE_CURRENT_SOURCE_DIR}
  LINK Eigen3::Eigen OpenMP::OpenMP_CXX)
