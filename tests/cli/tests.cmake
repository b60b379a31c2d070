# Tests of the job runner (cli/), included from tests/CMakeLists.txt.
# json_reader_test and jobs_test link the jobs library; bad_input_test and
# parts of jobs_test run the built `stickslip` binary (STICKSLIP_CLI_PATH).
stickslip_add_test(cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/json_reader_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/bad_input_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/jobs_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/journal_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/friction_jobs_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/ensemble_job_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/distributed_test.cc
  LIBS stickslip::jobs)
# The binary must be built before the tests that run it.
add_dependencies(cli_tests stickslip)

# The synthesize and identify jobs: bad trace data through the real
# binary, shipped data reproduced from their recipes, the example fit.
stickslip_add_test(cli_identify_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/identify_jobs_test.cc
  LIBS stickslip::jobs)
add_dependencies(cli_identify_tests stickslip)

# Hostile input through the real binary (exit 2, at most two short lines,
# nothing left behind, within 10 s and 1 GB), including the cases the fuzz
# targets (fuzz/) found; kill -9 at every commit rename and at random
# moments, then a rerun; the job budget ("limits").
stickslip_add_test(cli_hardening_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/hostile_inputs_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/crash_recovery_test.cc
  LIBS stickslip::jobs)
add_dependencies(cli_hardening_tests stickslip)

# Tests of identify on the independent reference corpus (tests/reference),
# through the binary (corpus_jobs.h): they need the corpus fixture.
function(stickslip_add_corpus_test name source timeout)
  add_executable(${name} ${CMAKE_CURRENT_LIST_DIR}/${source})
  target_link_libraries(${name} PRIVATE stickslip::jobs GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    STICKSLIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STICKSLIP_CLI_PATH="$<TARGET_FILE:stickslip>"
    STICKSLIP_REFERENCE_CORPUS_DIR="${STICKSLIP_REFERENCE_CORPUS_DIR}")
  add_dependencies(${name} stickslip)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${timeout} FIXTURES_REQUIRED reference_corpus)
endfunction()
# The default job on the corpus' lab-effect cases.
stickslip_add_corpus_test(cli_lab_corpus_tests lab_corpus_test.cc 600)
# The first job a lab user writes, across the rig's regimes (the automatic
# method), and the coverage of its intervals.
stickslip_add_corpus_test(cli_lab_default_tests lab_default_test.cc 900)

# Distributed runs under mpirun (tests/cli/mpi_test.cc): only when CMake
# found MPI. The test runs mpirun itself, with the variables that let Open
# MPI start as root (CI runs as root) and --oversubscribe for 3 processes
# on 2 cores.
if(STICKSLIP_HAVE_MPI)
  stickslip_add_test(cli_mpi_tests
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/mpi_test.cc
    LIBS stickslip::jobs)
  target_compile_definitions(cli_mpi_tests PRIVATE STICKSLIP_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(cli_mpi_tests stickslip)
endif()
