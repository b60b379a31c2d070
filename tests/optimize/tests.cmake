# Tests of the voltage design library (optimize/) and of the optimize job,
# included from tests/CMakeLists.txt.
stickslip_add_test(optimize_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/profile_budget_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/design_test.cc
  LIBS stickslip::optimize)
stickslip_add_test(optimize_job_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/optimize_job_test.cc
  LIBS stickslip::jobs)
add_dependencies(optimize_job_tests stickslip)
# End to end through identify's synthesize + fit.
stickslip_add_test(optimize_identify_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/dopt_identify_test.cc
  LIBS stickslip::optimize stickslip::identify)
