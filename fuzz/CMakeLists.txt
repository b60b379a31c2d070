# libFuzzer targets (clang only), built when STICKSLIP_FUZZ is ON in a build
# directory of their own; see fuzz/README.md. Everything in that build is
# compiled with -fsanitize=address,undefined and fuzzer instrumentation (the
# top-level CMakeLists.txt adds the flags), so a fuzzer finds memory errors
# and undefined behaviour as well as crashes and broken contracts.
#
# The job parser resolves data paths from fuzz/jobs/ (which need not exist):
# the seeds' "../data/trace_mu10_noisy.csv" is then fuzz/data/'s 8-row copy
# of the shipped trace, which keeps each execution fast.
foreach(target job_parser csv_reader result_writer)
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE stickslip::jobs)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target}_fuzzer PRIVATE
    STICKSLIP_FUZZ_JOB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/jobs")
endforeach()
