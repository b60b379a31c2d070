// bench/bench_optimize.cc — wall time of voltage designs (optimize/).
//
// Target (measured in docs/design.md): the mu = 2.0 stick-time design for
// the sine family — the problem and search of configs/design_paper_mu2.json —
// in <= 60 s wall on 2 cores, Release build, otherwise idle machine.
//
//   Design/paper_mu2_sine/threads:<n>   that design, one run, wall time;
//     counters: stick_time [s] of the best profile, baseline [s] (the paper's
//     4 + 4 sin(30 t) V), reduction (1 - best / baseline), evaluations,
//     simulations, robust (1 if the reported optimum changes by < 1 % at
//     100x tighter rtol), robust_change (that relative change).
//   Design/short_mu2_sine/threads:2      a 3 s horizon with 8 global samples
//     and one short local refinement: the CTest smoke test.
//
// The program exits with status 1 if any design failed, so the smoke test
// catches a broken optimizer, not just a crash.
#include <atomic>
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "stickslip/optimize/design.h"

namespace stickslip::optimize {
namespace {

std::atomic<int> g_failures{0};

// configs/design_paper_mu2.json, as structs (keep the two in step).
DesignProblem PaperMu2Problem(double t_a) {
  DesignProblem p;
  p.scenario.model.mu = 2.0;
  p.scenario.t_a = t_a;
  p.scenario.voltage = VoltageProfile::Sine(4.0, 4.0, 30.0);
  p.family = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  p.family.lower = {0.0, 0.0, 1.0};
  p.family.upper = {8.0, 8.0, 100.0};
  p.budget.v_peak = 8.0;
  p.budget.v_rms = 4.898979485566356;  // sqrt(24)
  return p;
}

SearchOptions PaperMu2Search(int threads) {
  SearchOptions s;
  s.seed = 1;
  s.global_samples = 48;
  s.local_starts = 2;
  s.max_iterations = 6;
  s.max_evaluations = 200;
  s.fd_relative_step = 1e-3;
  s.threads = threads;
  return s;
}

void Report(benchmark::State& state, const DesignResult& r) {
  if (!r.ok) {
    ++g_failures;
    state.SkipWithError(r.message.c_str());
    return;
  }
  state.counters["stick_time"] = r.best.stick_time;
  state.counters["baseline"] = r.baseline.stick_time;
  state.counters["reduction"] =
      r.baseline.stick_time > 0.0 ? 1.0 - r.best.stick_time / r.baseline.stick_time : 0.0;
  state.counters["evaluations"] = static_cast<double>(r.evaluations);
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["robust"] = r.robustness.passed ? 1.0 : 0.0;
  state.counters["robust_change"] = r.robustness.relative_change;
}

void BM_PaperMu2Sine(benchmark::State& state) {
  const DesignProblem p = PaperMu2Problem(30.0);
  const SearchOptions s = PaperMu2Search(static_cast<int>(state.range(0)));
  DesignResult r;
  for (auto _ : state) r = Optimize(p, s);
  Report(state, r);
}

void BM_ShortMu2Sine(benchmark::State& state) {
  const DesignProblem p = PaperMu2Problem(3.0);
  SearchOptions s = PaperMu2Search(static_cast<int>(state.range(0)));
  s.global_samples = 8;
  s.local_starts = 1;
  s.max_iterations = 1;
  s.max_evaluations = 20;
  DesignResult r;
  for (auto _ : state) r = Optimize(p, s);
  Report(state, r);
}

BENCHMARK(BM_PaperMu2Sine)
    ->Name("Design/paper_mu2_sine")
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_ShortMu2Sine)
    ->Name("Design/short_mu2_sine")
    ->ArgName("threads")
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace stickslip::optimize

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return stickslip::optimize::g_failures > 0 ? 1 : 0;
}
