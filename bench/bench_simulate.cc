// bench/bench_simulate.cc — speed and memory of the hybrid simulator.
//
// Targets (measurements in docs/performance.md), on one core of
// the 2-core reference machine, Release build:
//   * one 30 s simulation of the paper's set-up at the default tolerance,
//     mu = 0.3, 1.0 and 2.0, in <= 5 ms each (stretch 2 ms), with the
//     stick-time error against the rtol 1e-12 reference no larger than the
//     native DOP853's (dop853) in the same batch
//                                                     -> Simulate/default/...,
//                                                        Simulate/dop853/...
//   * the 351-point paper_fig3 sweep (mu = 0, 0.01, ..., 3.5) in <= 1 s wall
//     on 2 threads                                    -> Sweep/paper_fig3/...
//   * memory flat in the number of sweep points       -> SweepMemory/...
//
// Benchmarks (times are per run, wall clock where it says real_time):
//   Simulate/<variant>/mu:<mu>   one 30 s run, Scenario{} (the paper's set-up)
//     default         SimulatorOptions{} (the Taylor method), one
//                     HybridSimulator reused across iterations, as each sweep
//                     thread reuses its own
//     dop853          the same with method dop853 (the Runge-Kutta method)
//     fresh           SimulatorOptions{} through Simulate(): a new simulator
//                     (integrator memory) per run
//     simulate_job    fresh, recording what a simulate job records: the
//                     energy ledger, events, a sample every 5 ms (the
//                     yardstick of the Python package's simulate())
//     with_energy     RecordOptions with energy = true (the ledger)
//     paper_preset    PaperSimulatorOptions() (ode45 setting of the paper)
//     current_x1      the default with current_tol_scale = 1 (the native
//                     methods' default relaxes the current's tolerance x10)
//     method:<name>   each Method at the default tolerances (mu = 1.0 only)
//   counters: steps, rhs_evaluations (for taylor: expansions), events (mode
//   decisions), stick_time [s], err_vs_rtol1e-12 = |stick_time - stick_time
//   of the reference| [s], and alpha_err [rad], omega_err [rad/s] = the
//   final state's distance to the reference's (what mu = 0.3, which never
//   sticks, is judged by). The reference is dop853 at rtol 1e-12, atol
//   1e-14, made once per mu outside the timed loop.
//
//   Sweep/paper_fig3/threads:<n>[/check_convergence]   RunSweep over the 351
//   points, wall time; counters points, failed, unconverged, steps (total).
//   Sweep/paper_fig3_dop853/threads:<n>   the same with dop853.
//
//   SweepMemory/points:<n>/t_a:<t>   peak RSS (getrusage ru_maxrss) of a fresh
//   child process (this program re-executed) that runs one sweep of n points
//   on 2 threads and discards the results as they arrive, as the CLI does
//   after writing them. A fresh process per size, because ru_maxrss is a
//   high-water mark: inside one process the first large run would hide the
//   others. Flat memory means peak_rss_MiB does not grow with n.
//
// The program exits with status 1 if any simulation or sweep failed, so the
// CTest smoke test catches a broken simulator, not just a crash.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "child_process.h"

#include "stickslip/hybrid_simulator.h"
#include "stickslip/sweep.h"

namespace stickslip {
namespace {

std::atomic<int> g_failures{0};

void Fail(benchmark::State& state, const std::string& message) {
  ++g_failures;
  state.SkipWithError(message.c_str());
}

Scenario PaperScenario(double mu) {
  Scenario scenario;  // defaults are the paper's set-up, t_a = 30 s
  scenario.model.mu = mu;
  return scenario;
}

std::string MuLabel(double mu) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "mu:%.1f", mu);
  return buf;
}

// A tight run (dop853, rtol 1e-12, atol 1e-14) per mu, computed once and
// cached; ok == false if that run failed.
const SimulationResult& Reference(double mu) {
  static std::map<double, SimulationResult> cache;
  const auto it = cache.find(mu);
  if (it != cache.end()) return it->second;
  SimulatorOptions tight;
  tight.method = Method::kDop853;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  return cache.emplace(mu, Simulate(PaperScenario(mu), tight, RecordOptions::None()))
      .first->second;
}

void SetCounters(benchmark::State& state, const SimulationResult& r,
                 double mu) {
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs_evaluations"] =
      static_cast<double>(r.stats.rhs_evaluations);
  state.counters["events"] = static_cast<double>(r.num_events);
  state.counters["stick_time"] = r.stick_time;
  const SimulationResult& ref = Reference(mu);
  const double nan = std::nan("");
  state.counters["err_vs_rtol1e-12"] = ref.ok ? std::fabs(r.stick_time - ref.stick_time) : nan;
  state.counters["alpha_err"] = ref.ok ? std::fabs(r.final_alpha - ref.final_alpha) : nan;
  state.counters["omega_err"] = ref.ok ? std::fabs(r.final_omega - ref.final_omega) : nan;
}

// One 30 s run per iteration with a simulator reused across iterations.
void BM_SimulateReused(benchmark::State& state, double mu,
                       SimulatorOptions options, RecordOptions record) {
  const Scenario scenario = PaperScenario(mu);
  HybridSimulator simulator;
  SimulationResult result;
  for (auto _ : state) {
    result = simulator.Run(scenario, options, record);
    // On the whole struct, not on the double: with GCC, benchmark 1.7's
    // DoNotOptimize on a double lvalue can corrupt it (google/benchmark#903,
    // GCC PR 92597); seen here as stick_time = 6.9e-310.
    benchmark::DoNotOptimize(result);
  }
  if (!result.ok) return Fail(state, result.message);
  SetCounters(state, result, mu);
}

// One 30 s run per iteration through Simulate(): a fresh simulator each time.
void BM_SimulateFresh(benchmark::State& state, double mu,
                      SimulatorOptions options, RecordOptions record) {
  const Scenario scenario = PaperScenario(mu);
  SimulationResult result;
  for (auto _ : state) {
    result = Simulate(scenario, options, record);
    // On the whole struct, not on the double: with GCC, benchmark 1.7's
    // DoNotOptimize on a double lvalue can corrupt it (google/benchmark#903,
    // GCC PR 92597); seen here as stick_time = 6.9e-310.
    benchmark::DoNotOptimize(result);
  }
  if (!result.ok) return Fail(state, result.message);
  SetCounters(state, result, mu);
}

// The paper_fig3 sweep: mu = 0, 0.01, ..., 3.5 (351 points), 30 s each.
void BM_SweepPaperFig3(benchmark::State& state, int threads,
                       bool check_convergence, SimulatorOptions options) {
  const Scenario base = PaperScenario(1.0);
  const std::vector<SweepAxis> axes{{"mu", RangeValues(0.0, 3.5, 0.01)}};
  SweepOptions sweep;
  sweep.threads = threads;
  sweep.check_convergence = check_convergence;
  long points = 0, failed = 0, unconverged = 0, steps = 0;
  std::string error;
  for (auto _ : state) {
    points = failed = unconverged = steps = 0;
    const bool ok = RunSweep(
        base, options, axes, sweep, /*skip=*/{},
        [&](const SweepPoint& p) {
          ++points;
          if (!p.ok) ++failed;
          if (p.convergence_checked && !p.converged) ++unconverged;
          steps += p.steps;
        },
        &error);
    if (!ok) {
      error = "RunSweep: " + error;
      break;
    }
    if (failed > 0) {
      error = std::to_string(failed) + " sweep points failed";
      break;
    }
  }
  if (!error.empty()) return Fail(state, error);
  state.counters["points"] = static_cast<double>(points);
  state.counters["failed"] = static_cast<double>(failed);
  state.counters["unconverged"] = static_cast<double>(unconverged);
  state.counters["steps"] = static_cast<double>(steps);
}

// --- Memory: one sweep in a fresh child process. ---------------------------

constexpr const char* kChildFlag = "--sweep-memory-child";

// Child side: a sweep of `points` values of mu spread over [0, 3.5], horizon
// t_a, on `threads` threads. Results are consumed and dropped. Exit status 0
// when every point succeeded.
int RunSweepMemoryChild(long points, double t_a, int threads) {
  Scenario base = PaperScenario(1.0);
  base.t_a = t_a;
  const double step = points > 1 ? 3.5 / static_cast<double>(points - 1) : 1.0;
  const std::vector<SweepAxis> axes{{"mu", RangeValues(0.0, 3.5, step)}};
  if (SweepSize(axes) != points) {
    std::fprintf(stderr, "sweep-memory child: %ld points instead of %ld\n",
                 SweepSize(axes), points);
    return 1;
  }
  SweepOptions sweep;
  sweep.threads = threads;
  long failed = 0;
  std::string error;
  const bool ok = RunSweep(
      base, SimulatorOptions{}, axes, sweep, {},
      [&](const SweepPoint& p) {
        if (!p.ok) ++failed;
      },
      &error);
  if (!ok) {
    std::fprintf(stderr, "sweep-memory child: %s\n", error.c_str());
    return 1;
  }
  if (failed > 0) {
    std::fprintf(stderr, "sweep-memory child: %ld points failed\n", failed);
    return 1;
  }
  return 0;
}

// Parent side: re-executes this program as the child and reads the child's
// peak resident set size (bench/child_process.h).
void BM_SweepMemory(benchmark::State& state, long points, double t_a) {
  const int threads = 2;
  long max_rss_kib = 0;
  std::string error;
  for (auto _ : state) {
    if (!bench::RunChildPeakRss("/proc/self/exe",
                                {kChildFlag, std::to_string(points), std::to_string(t_a),
                                 std::to_string(threads)},
                                /*quiet=*/false, &max_rss_kib, &error)) {
      error = "sweep-memory child: " + error;
      break;
    }
  }
  if (!error.empty()) return Fail(state, error);
  state.counters["points"] = static_cast<double>(points);
  state.counters["peak_rss_MiB"] = static_cast<double>(max_rss_kib) / 1024.0;
}

void RegisterAll() {
  using benchmark::kMillisecond;
  const std::vector<double> mus{0.3, 1.0, 2.0, 3.0};

  RecordOptions with_energy;
  with_energy.energy = true;
  SimulatorOptions current_x1;
  current_x1.current_tol_scale = 1.0;

  for (double mu : mus) {
    const std::string m = MuLabel(mu);
    benchmark::RegisterBenchmark(("Simulate/default/" + m).c_str(),
                                 BM_SimulateReused, mu, SimulatorOptions{}, RecordOptions{})
        ->Unit(kMillisecond);
  }
  SimulatorOptions dop853;
  dop853.method = Method::kDop853;
  for (double mu : mus) {
    benchmark::RegisterBenchmark(("Simulate/dop853/" + MuLabel(mu)).c_str(),
                                 BM_SimulateReused, mu, dop853, RecordOptions{})
        ->Unit(kMillisecond);
  }
  for (double mu : mus) {
    benchmark::RegisterBenchmark(("Simulate/current_x1/" + MuLabel(mu)).c_str(),
                                 BM_SimulateReused, mu, current_x1, RecordOptions{})
        ->Unit(kMillisecond);
  }
  for (double mu : mus) {
    benchmark::RegisterBenchmark(("Simulate/fresh/" + MuLabel(mu)).c_str(),
                                 BM_SimulateFresh, mu, SimulatorOptions{}, RecordOptions{})
        ->Unit(kMillisecond);
  }
  // What a simulate job records with its default output (and the Python
  // package's simulate() computes): a fresh simulator, the energy ledger,
  // the events and a trajectory sample every 5 ms.
  RecordOptions job_record;
  job_record.energy = true;
  for (int i = 0; i <= 6000; ++i) job_record.sample_times.push_back(std::min(i * 0.005, 30.0));
  for (double mu : mus) {
    benchmark::RegisterBenchmark(("Simulate/simulate_job/" + MuLabel(mu)).c_str(),
                                 BM_SimulateFresh, mu, SimulatorOptions{}, job_record)
        ->Unit(kMillisecond);
  }
  for (double mu : mus) {
    benchmark::RegisterBenchmark(("Simulate/with_energy/" + MuLabel(mu)).c_str(),
                                 BM_SimulateReused, mu, SimulatorOptions{}, with_energy)
        ->Unit(kMillisecond);
  }
  for (double mu : mus) {
    benchmark::RegisterBenchmark(
        ("Simulate/paper_preset/" + MuLabel(mu)).c_str(), BM_SimulateReused,
        mu, PaperSimulatorOptions(), RecordOptions{})
        ->Unit(kMillisecond);
  }
  for (Method method :
       {Method::kTaylor, Method::kDop853, Method::kArkodeFehlberg78, Method::kArkodeVerner65,
        Method::kArkodeDormandPrince54, Method::kCvodeBdf,
        Method::kCvodeAdams}) {
    SimulatorOptions options;  // default tolerances
    options.method = method;
    benchmark::RegisterBenchmark(
        (std::string("Simulate/method:") + MethodName(method) + "/" +
         MuLabel(1.0))
            .c_str(),
        BM_SimulateReused, 1.0, options, RecordOptions{})
        ->Unit(kMillisecond);
  }

  for (int threads : {1, 2}) {
    for (bool check : {false, true}) {
      std::string name = "Sweep/paper_fig3/threads:" + std::to_string(threads);
      if (check) name += "/check_convergence";
      benchmark::RegisterBenchmark(name.c_str(), BM_SweepPaperFig3, threads,
                                   check, SimulatorOptions{})
          ->Unit(kMillisecond)
          ->UseRealTime()
          ->Iterations(1);
    }
  }
  for (int threads : {1, 2}) {
    const std::string name = "Sweep/paper_fig3_dop853/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(name.c_str(), BM_SweepPaperFig3, threads, false, dop853)
        ->Unit(kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
  }

  // 50 and 351 points at the paper's 30 s horizon; 2000 points at 3 s to
  // keep the run short (per-point memory does not depend on t_a beyond the
  // events of one run, which are dropped when the point is done).
  const struct {
    long points;
    double t_a;
  } memory_cases[] = {{50, 30.0}, {351, 30.0}, {2000, 3.0}};
  for (const auto& c : memory_cases) {
    char name[96];
    std::snprintf(name, sizeof name, "SweepMemory/points:%ld/t_a:%g",
                  c.points, c.t_a);
    benchmark::RegisterBenchmark(name, BM_SweepMemory, c.points, c.t_a)
        ->Unit(kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
  }
}

}  // namespace
}  // namespace stickslip

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], stickslip::kChildFlag) == 0) {
    if (argc != 5) {
      std::fprintf(stderr, "usage: %s %s POINTS T_A THREADS\n", argv[0],
                   stickslip::kChildFlag);
      return 2;
    }
    return stickslip::RunSweepMemoryChild(std::atol(argv[2]),
                                          std::atof(argv[3]),
                                          std::atoi(argv[4]));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  stickslip::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return stickslip::g_failures > 0 ? 1 : 0;
}
