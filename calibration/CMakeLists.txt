# Designs, response surfaces, ANOVA, optimisation, and the studies that join them (design/, rsm/,
# optimize/, table/, study/). Simulations reach it only through the evaluator interface
# (evaluate/evaluator.hpp: a point of named parameters in, quantities with mean, sd, n and samples
# out, and a batch form for many points), so it links no dem/ or imaging/ and includes nothing of
# bench/ (cmake/layering.rules: common/ and itself only). Its own evaluators are analytic, with
# known answers (evaluate/analytic.hpp); the virtual lab tests implement the interface in bench/
# (bench/campaign/lab_evaluator.hpp: one child `calbench run TEST --set ...` per point), and the
# campaign runner and its MPI workers evaluate every run through it.
calbench_add_library(calbench_calibration ${CMAKE_CURRENT_SOURCE_DIR}
  LINK Eigen3::Eigen GSL::gsl)
