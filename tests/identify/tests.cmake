# Tests of the identification library (identify/), included from
# tests/CMakeLists.txt. Every simulation here uses short traces (0.5-3 s) so
# that the whole suite stays well under a minute on 2 cores.
stickslip_add_test(identify_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/trace_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/synthesize_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/fit_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/friction_fit_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/sensors_test.cc
  LIBS stickslip::identify)
