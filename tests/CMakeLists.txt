include(GoogleTest)

# One helper to add a GoogleTest executable; tests run from the source root so
# that configs/ and data/ resolve as they do for a user.
function(stickslip_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    STICKSLIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STICKSLIP_CLI_PATH="$<TARGET_FILE:stickslip>")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${name})
endfunction()

# The independent reference simulator and its corpus of lab recordings
# (tests/reference/, Python); first, so that later suites can require the
# reference_corpus fixture and read STICKSLIP_REFERENCE_CORPUS_DIR.
include(${CMAKE_CURRENT_SOURCE_DIR}/reference/tests.cmake)

# libsim
stickslip_add_test(libsim_tests
  SOURCES libsim/model_test.cc libsim/voltage_test.cc
          libsim/hybrid_simulator_test.cc libsim/closed_form_test.cc
          libsim/paper_curve_test.cc libsim/sensitivity_sweep_test.cc
          libsim/dop853_test.cc libsim/automaton_test.cc libsim/bifurcation_test.cc
          libsim/friction_test.cc libsim/friction_model_test.cc libsim/taylor_test.cc
          libsim/guard_locator_test.cc
  LIBS stickslip::sim)
# dop853_test.cc, automaton_test.cc, friction_model_test.cc, taylor_test.cc and
# guard_locator_test.cc check internal building blocks of libsim/src.
target_include_directories(libsim_tests PRIVATE ${PROJECT_SOURCE_DIR}/libsim/src)

# Shared estimation layer (estimation/)
include(${CMAKE_CURRENT_SOURCE_DIR}/estimation/tests.cmake)

# Uncertainty propagation (uq/)
include(${CMAKE_CURRENT_SOURCE_DIR}/uq/tests.cmake)

# Identification (identify/)
include(${CMAKE_CURRENT_SOURCE_DIR}/identify/tests.cmake)

# CLI / JSON jobs
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/tests.cmake)

# Voltage design (optimize/)
include(${CMAKE_CURRENT_SOURCE_DIR}/optimize/tests.cmake)

# The installed CMake package, used by a project outside the tree
include(${CMAKE_CURRENT_SOURCE_DIR}/package/tests.cmake)

# The Python package (python/): pytest suites against the built CLI
include(${CMAKE_CURRENT_SOURCE_DIR}/python/tests.cmake)
