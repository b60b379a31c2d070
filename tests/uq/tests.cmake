# Tests of the uncertainty-propagation library (uq/), included from
# tests/CMakeLists.txt: samplers against closed forms, the random streams
# against Random123's known answers, QMC nets and error rates, exact
# quantiles against sorting, and ensembles of short simulations with
# closed-form answers.
stickslip_add_test(uq_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/distribution_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/random_stream_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/qmc_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/statistics_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/ensemble_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/random_field_test.cc
  LIBS stickslip::uq)
