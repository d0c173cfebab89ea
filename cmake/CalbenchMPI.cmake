# MPI for `mpirun -np N calbench calibrate` (bench/campaign/mpi/): optional, so the default build
# and every test need no MPI. CALBENCH_WITH_MPI = AUTO (on if find_package(MPI COMPONENTS CXX) finds
# one, e.g. Debian's openmpi-bin + libopenmpi-dev), ON (an error without it) or OFF (never looked for).
# Included after the targets exist: it adds MPI to calbench_bench, whose PUBLIC definition
# CALBENCH_HAVE_MPI the sources and the tests (tests/bench/test_calibrate_mpi.cpp) test for.
set(CALBENCH_WITH_MPI AUTO CACHE STRING "MPI campaigns (calbench calibrate under mpirun): AUTO, ON or OFF")
set_property(CACHE CALBENCH_WITH_MPI PROPERTY STRINGS AUTO ON OFF)

set(CALBENCH_HAVE_MPI OFF)
if(CALBENCH_WITH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(CALBENCH_HAVE_MPI ON)
elseif(CALBENCH_WITH_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(CALBENCH_HAVE_MPI ON)
  endif()
elseif(NOT CALBENCH_WITH_MPI STREQUAL "OFF")
  message(FATAL_ERROR "CALBENCH_WITH_MPI is '${CALBENCH_WITH_MPI}'; expected AUTO, ON or OFF")
endif()

if(CALBENCH_HAVE_MPI)
  # The C bindings only (MPI_Init, MPI_Send, ...): OpenMPI's C++ bindings are deprecated.
  target_compile_definitions(MPI::MPI_CXX INTERFACE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  target_link_libraries(calbench_bench PUBLIC MPI::MPI_CXX)
  target_compile_definitions(calbench_bench PUBLIC CALBENCH_HAVE_MPI=1)
  message(STATUS "calbench: MPI campaigns on (MPI ${MPI_CXX_VERSION})")
else()
  message(STATUS "calbench: MPI campaigns off (CALBENCH_WITH_MPI=${CALBENCH_WITH_MPI})")
endif()
