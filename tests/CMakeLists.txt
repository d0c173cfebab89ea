# One Catch2 executable per source folder (tests/<folder>/ mirrors <folder>/). Every test case
# carries one of the label tags below; each becomes a ctest label, so `ctest -L physics` or
# `ctest -LE slow` select by kind; select a folder by name, `ctest -R '^dem/'` (catch_discover_tests
# cannot pass a list of labels). The default suite (the test presets) leaves out `slow`.
#   physics     a result compared with a closed form or an independent reference: an analytic
#               solution, a CVODE integration, a published value, another code's answer
#   statistics  a statistical method against its definition, a textbook example or a certified value
#   unit        code doing what it says: identities (neutral values, restarts, thread counts,
#               caches), parsing, errors, bookkeeping
#   cli         the calbench program run as a user runs it
#   regression  a number this code produced earlier, pinned so that it cannot drift unnoticed; the
#               pins kept in files (tests/support/golden.hpp) are rewritten by a run with
#               CALBENCH_REGENERATE=1, the ones written in a test say there where they came from
#   slow        long physics runs, outside the default suite
include(Catch)
set(CALBENCH_TEST_LABELS unit statistics physics cli regression slow)

add_library(calbench_catch_main OBJECT main.cpp)
target_link_libraries(calbench_catch_main PUBLIC Catch2::Catch2)

function(calbench_add_test_folder folder)
  cmake_parse_arguments(ARG "" "" "LINK" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target calbench_tests_${folder})
  add_executable(${target} ${sources} $<TARGET_OBJECTS:calbench_catch_main>)
  target_link_libraries(${target} PRIVATE Catch2::Catch2 ${ARG_LINK})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    CALBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CALBENCH_EXE="$<TARGET_FILE:calbench>")
  add_dependencies(${target} calbench)
  calbench_warnings(${target})
  set(unlabelled "")
  foreach(label IN LISTS CALBENCH_TEST_LABELS)
    # --warn NoTests: a ctest entry whose name selects no case fails instead of passing empty (a ';'
    # in a case's name splits it into two entries, neither of which names the case).
    catch_discover_tests(${target} TEST_SPEC "[${label}]" TEST_PREFIX "${folder}/${label}: "
                         EXTRA_ARGS --warn NoTests PROPERTIES LABELS ${label} TIMEOUT 1500)
    string(APPEND unlabelled "~[${label}]")
  endforeach()
  # A test case without a label tag still runs, under the label `unlabelled`.
  catch_discover_tests(${target} TEST_SPEC "${unlabelled}" TEST_PREFIX "${folder}/unlabelled: "
                       EXTRA_ARGS --warn NoTests PROPERTIES LABELS unlabelled)
endfunction()

calbench_add_test_folder(calibration LINK calbench_calibration calbench_data)
calbench_add_test_folder(dem LINK calbench_dem SUNDIALS::cvode SUNDIALS::nvecserial)
calbench_add_test_folder(imaging LINK calbench_imaging)
calbench_add_test_folder(bench LINK "$<LINK_LIBRARY:WHOLE_ARCHIVE,calbench_bench>")
calbench_add_test_folder(data LINK calbench_data)

# The layering of the folders (cmake/layering.rules): the checker must report a bad include by file,
# line and rule on a tree made for it, and find none in this one.
add_test(NAME "layering/unit: the include checker names each bad include by file, line and rule, and this tree has none"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/layering/test_layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties("layering/unit: the include checker names each bad include by file, line and rule, and this tree has none"
                     PROPERTIES LABELS unit TIMEOUT 120)
