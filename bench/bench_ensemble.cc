// bench/bench_ensemble.cc — speed and memory of the ensemble job.
//
// Targets (measurements in docs/ensembles.md), Release build, the 2-core
// reference machine:
//   * 10 000 samples of the 30 s paper run (mu uniform on [0.5, 2.5]) in
//     <= 120 s wall on 2 threads, outputs included  -> Ensemble/paper/...
//   * memory flat in N: peak RSS of the whole job (simulation, journal,
//     outputs, statistics) for 1e3 and 1e5 samples; the 1e5 run uses a
//     0.5 s horizon to stay short                   -> EnsembleMemory/...
//
// Benchmarks (wall time, one iteration each):
//   Ensemble/paper/samples:<n>/threads:<t>   RunCommand on an ensemble job
//     (plots off) in a scratch directory; counters samples,
//     stick_time_mean [s], samples_per_second.
//   EnsembleMemory/samples:<n>/t_a:<t>   the built `stickslip run` of the same
//     kind of job in a fresh child process (bench/child_process.h);
//     counters samples, peak_rss_MiB. Flat memory means peak_rss_MiB does not
//     grow with n.
//
// The program exits with status 1 if a job failed.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "child_process.h"
#include "job.h"
#include "json_reader.h"

namespace stickslip {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_failures{0};

void Fail(benchmark::State& state, const std::string& message) {
  ++g_failures;
  state.SkipWithError(message.c_str());
}

// A scratch directory holding job.json; removed at scope exit.
class Scratch {
 public:
  Scratch(long samples, double t_a) {
    static int counter = 0;
    dir_ = fs::temp_directory_path() /
           ("stickslip_bench_ensemble_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "job.json")
        << R"({"job": "ensemble", "t_a": )" << t_a << R"(, "ensemble": {"samples": )" << samples
        << R"(, "seed": 1, "parameters": {"mu": {"distribution": "uniform", "lower": 0.5, )"
        << R"("upper": 2.5}}}, "output": {"plot": false}})";
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

void BM_Ensemble(benchmark::State& state, long samples, int threads) {
  Scratch scratch(samples, 30.0);
  cli::RunReport report;
  int code = 0;
  std::ostringstream out, err;
  for (auto _ : state) {
    cli::RunRequest request;
    request.job_file = scratch.dir() / "job.json";
    request.out_dir = scratch.dir() / "out";
    request.threads = threads;
    request.quiet = true;
    code = cli::RunCommand(request, out, err, &report);
  }
  if (code != 0) return Fail(state, "ensemble job failed: " + err.str());
  const cli::Json r = cli::Json::parse(std::ifstream(scratch.dir() / "out/result.json"));
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["stick_time_mean"] = r["statistics"]["stick_time"]["mean"].get<double>();
  state.counters["samples_per_second"] =
      benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}

void BM_EnsembleMemory(benchmark::State& state, long samples, double t_a) {
  Scratch scratch(samples, t_a);
  long peak_kib = 0;
  std::string error;
  for (auto _ : state) {
    if (!bench::RunChildPeakRss(STICKSLIP_CLI_PATH,
                                {"run", (scratch.dir() / "job.json").string(), "--out",
                                 (scratch.dir() / "out").string(), "--threads", "2", "--quiet"},
                                /*quiet=*/true, &peak_kib, &error)) {
      break;
    }
  }
  if (!error.empty()) return Fail(state, error);
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["peak_rss_MiB"] = static_cast<double>(peak_kib) / 1024.0;
}

void RegisterAll() {
  for (long n : {1000L, 10000L}) {
    for (int threads : {1, 2}) {
      if (n == 10000 && threads == 1) continue;  // 3 minutes; the target is 2 threads
      const std::string name =
          "Ensemble/paper/samples:" + std::to_string(n) + "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(name.c_str(), BM_Ensemble, n, threads)
          ->Unit(benchmark::kSecond)
          ->Iterations(1)
          ->UseRealTime();
    }
  }
  for (long n : {1000L, 100000L}) {
    const std::string name = "EnsembleMemory/samples:" + std::to_string(n) + "/t_a:0.5";
    benchmark::RegisterBenchmark(name.c_str(), BM_EnsembleMemory, n, 0.5)
        ->Unit(benchmark::kSecond)
        ->Iterations(1)
        ->UseRealTime();
  }
}

}  // namespace
}  // namespace stickslip

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  stickslip::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return stickslip::g_failures.load() == 0 ? 0 : 1;
}
