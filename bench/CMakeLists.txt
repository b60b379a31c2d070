# Google Benchmark programs (libbenchmark-dev). See bench/README.md.
#
# stickslip_add_bench(NAME LIB SMOKE_ARGS...) builds bench NAME.cc against LIB
# and registers NAME_smoke: one short benchmark run, so CI notices a benchmark
# program that no longer builds, crashes or reports a failure (it exits 1
# then). It checks no timing: CI machines are too noisy for that.
function(stickslip_add_bench name lib)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${lib} benchmark::benchmark)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  if(STICKSLIP_BUILD_TESTS)
    add_test(NAME ${name}_smoke COMMAND ${name} ${ARGN})
    set_tests_properties(${name}_smoke PROPERTIES LABELS bench TIMEOUT 300)
  endif()
endfunction()

# One 30 s paper run per mu and method, the paper_fig3 sweep, sweep memory.
stickslip_add_bench(bench_simulate stickslip::sim
  "--benchmark_filter=^Simulate/default/mu:1.0$" --benchmark_min_time=0.01)

# Voltage design (optimize/): the mu = 2.0 sine design of
# configs/design_paper_mu2.json, target <= 60 s wall on 2 threads.
stickslip_add_bench(bench_optimize stickslip::optimize
  "--benchmark_filter=^Design/short_mu2_sine/")

# Identification (identify/): mu, b_m, k_e from a 10 s, 1 kHz, two-channel
# trace, guesses a factor 2 off; target <= 3 s wall on 2 cores.
stickslip_add_bench(bench_identify stickslip::identify
  "--benchmark_filter=^(Fit/mu:1.5|Lab)/trace_s:1/")

# Ensembles (the ensemble job through the jobs library): 10 000 samples of the
# 30 s paper run, target <= 120 s wall on 2 threads; peak RSS of the built
# `stickslip` for 1e3 and 1e5 samples (memory flat in N).
stickslip_add_bench(bench_ensemble stickslip::jobs
  "--benchmark_filter=^EnsembleMemory/samples:1000/")
target_compile_definitions(bench_ensemble PRIVATE STICKSLIP_CLI_PATH="$<TARGET_FILE:stickslip>")
add_dependencies(bench_ensemble stickslip)
