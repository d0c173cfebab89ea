# Designs, response surfaces, ANOVA, optimisation, campaigns and gap diagnosis. Simulations reach it
# only through the evaluator interface, so it links no dem/ or imaging/.
calbench_add_library(calbench_calibration ${CMAKE_CURRENT_SOURCE_DIR}
  LINK Eigen3::Eigen GSL::gsl)
