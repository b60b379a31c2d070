# Google Benchmark programs (libbenchmark-dev). See bench/README.md.
add_executable(bench_simulate bench_simulate.cc)
target_link_libraries(bench_simulate PRIVATE stickslip::sim benchmark::benchmark)
target_compile_options(bench_simulate PRIVATE -Wall -Wextra)

# Smoke test: one short benchmark run, so CI notices a benchmark program that
# no longer builds, crashes or reports a failed simulation (it exits 1 then).
# It checks no timing: CI machines are too noisy for that.
if(STICKSLIP_BUILD_TESTS)
  add_test(NAME bench_simulate_smoke
           COMMAND bench_simulate "--benchmark_filter=^Simulate/default/mu:1.0$"
                   --benchmark_min_time=0.01)
  set_tests_properties(bench_simulate_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# Voltage design (optimize/): the mu = 2.0 sine design of
# configs/design_paper_mu2.json, target <= 60 s wall on 2 threads.
add_executable(bench_optimize bench_optimize.cc)
target_link_libraries(bench_optimize PRIVATE stickslip::optimize benchmark::benchmark)
target_compile_options(bench_optimize PRIVATE -Wall -Wextra)
if(STICKSLIP_BUILD_TESTS)
  add_test(NAME bench_optimize_smoke
           COMMAND bench_optimize "--benchmark_filter=^Design/short_mu2_sine/")
  set_tests_properties(bench_optimize_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# Identification (identify/): mu, b_m, k_e from a 10 s, 1 kHz, two-channel
# trace, guesses a factor 2 off; issue 3's target is <= 3 s wall on 2 cores.
add_executable(bench_identify bench_identify.cc)
target_link_libraries(bench_identify PRIVATE stickslip::identify benchmark::benchmark)
target_compile_options(bench_identify PRIVATE -Wall -Wextra)
if(STICKSLIP_BUILD_TESTS)
  add_test(NAME bench_identify_smoke
           COMMAND bench_identify "--benchmark_filter=^Fit/mu:1.5/trace_s:1/")
  set_tests_properties(bench_identify_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()
