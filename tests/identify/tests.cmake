# Tests of the identification library (identify/), included from
# tests/CMakeLists.txt. Every simulation here uses short traces (0.5-3 s) so
# that the whole suite stays well under a minute on 2 cores.
stickslip_add_test(identify_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/trace_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/synthesize_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/fit_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/friction_fit_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/sensors_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/shooting_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/adequacy_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/method_choice_test.cc
  LIBS stickslip::identify)
# shooting_test.cc checks building blocks of identify/src (window planning,
# the shifted voltage).
target_include_directories(identify_tests PRIVATE ${PROJECT_SOURCE_DIR}/identify/src)

# Multiple shooting on the independent corpus' records (long chaotic ones,
# 100 Hz, static, viscous and Stribeck friction, two experiments): needs the
# reference_corpus fixture (tests/reference/tests.cmake) and reads
# recordings with the CLI's trace reader. Label identify_corpus_tests.
add_executable(identify_corpus_tests ${CMAKE_CURRENT_LIST_DIR}/corpus_shooting_test.cc)
target_link_libraries(identify_corpus_tests PRIVATE stickslip::identify stickslip::jobs
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(identify_corpus_tests PRIVATE
  STICKSLIP_REFERENCE_CORPUS_DIR="${STICKSLIP_REFERENCE_CORPUS_DIR}")
gtest_discover_tests(identify_corpus_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED reference_corpus
                                LABELS identify_corpus_tests)
