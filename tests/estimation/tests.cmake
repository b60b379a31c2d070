# Tests of the shared estimation layer (estimation/): start designs, the
# simulator pool and the sampled-trajectory Jacobian, included from
# tests/CMakeLists.txt. Analytic functions, plus 0.3 s simulations where the
# determinism across thread counts is checked.
stickslip_add_test(estimation_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/start_design_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/sampled_jacobian_test.cc
  LIBS stickslip::estimation)
