// bench/bench_identify.cc — wall time of fitting mu, b_m, k_e to a trace.
//
// Target: a 10 s trace sampled at 1 kHz on both channels (current
// and angle), guesses a factor 2 off in every parameter, fitted in <= 3 s
// wall on the 2-core reference machine (Release build, 2 threads).
//
//   Fit/mu:<mu>/trace_s:<T>/noise:<0|1>/guess:<0.5|2>/rtol:<r>
//     mu     the true friction coefficient: 1.5 (regular motion over 10 s);
//            1.0 is near the chaotic band 1.05-1.2, where over 10 s the
//            single-shooting cost has basins narrower than the noise moves
//            the minimum (measured: the fit lands thousands of SE off)
//     T      trace length [s] (10 = the target; 1 for the CTest smoke run)
//     noise  0: noise-free; 1: 0.05 A on the current and a 1000-count
//            encoder on the angle (sd 1.8e-3 rad), seed 7
//     guess  every initial guess = truth x this factor
//     rtol   simulator rtol of the fit (the data are made at 1e-10)
//   Measured (docs/identification.md, "Speed"): 0.34-0.56 s at the default
//   rtol 1e-10 with the native DOP853 (CVODE Adams: 2.6-4.8 s), mu = 1.5;
//   the Taylor method 2.2x faster than DOP853 in one batch.
//   Defaults of FitOptions otherwise (growing horizon from 0.1 s, central
//   differences with calibrated steps, 2 threads). One iteration, real time.
//   Counters: simulations, iterations, digits_worst (the fewest digits of
//   agreement with the truth among mu, b_m, k_e), worst_z (largest
//   |estimate - truth| / SE; noisy data only).
//
//   Lab/trace_s:<T>/guess:<g>
//     a lab recording: 0.05 A current noise, a 1000-count floor encoder,
//     current offset 0.03 A, gain 1.02, a 2 ms delay (seed 7), mu = 1.5;
//     the encoder declared, everything else left to the default job (mu,
//     b_m, k_e plus current_offset, current_gain, delay, angle_offset).
//     Target: T = 10 s in <= 3 s wall.
//   Compare/trace_s:<T>
//     the same recording, four candidates: the default; + mu_static; the
//     delay fixed at 0; no sensor parameters. Target: <= 15 s wall.
//
//   Fit/mu:1.5/trace_s:10/noise:1/guess:2/rtol:1e-10/solver:dop853
//     the same fit with the dop853 method (the Runge-Kutta method), to
//     compare in one batch.
//
// FitCorpus/<recording>/method:<ss|ms>/mu_guess:<f>[/profile][/solver:dop853]
//   Long records of the independent reference corpus (tests/reference;
//   made by the CTest fixture reference_corpus into build/reference_corpus,
//   or by `python3 tests/reference/make_corpus.py build --out DIR` with
//   STICKSLIP_REFERENCE_CORPUS=DIR): mu = 2.5 chaotic records (10 s and
//   20 s, Gaussian angle noise 2e-3 rad or a 1000-count floor encoder,
//   0.05 A), noise-free mu = 2.5 and mu = 0.6. The fit starts from mu x f
//   (b_m, k_e at the truth; f = 1.3 leaves the rig at rest: mu = 3.25 is
//   above the breakaway threshold 2.83), by single or multiple shooting
//   (automatic windows), profiles of mu, b_m, k_e if /profile. Target:
//   <= 30 s wall per fit on 2 cores. Counters: windows, simulations,
//   worst_z (noisy records), digits_worst (noise-free), covered (profiles
//   covering the truth, of 3), start_search (1 if it ran). /solver:dop853:
//   the 10 s Gaussian chaotic record's fit with the dop853 method.
//
// Exits 1 if a fit fails, so the smoke test catches a broken fit.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "stickslip/identify/compare.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

std::atomic<int> g_failures{0};

// Fits x with o in the timed loop into *r; false (the benchmark skipped
// with the message, a failure counted) if the fit failed.
bool TimedFit(benchmark::State& state, const Experiment& x, const FitOptions& o, FitReport* r) {
  for (auto _ : state) {
    *r = Fit({x}, o);
    if (!r->ok) {
      state.SkipWithError(r->message.c_str());
      ++g_failures;
      return false;
    }
  }
  return true;
}

void BM_Fit(benchmark::State& state, double mu, double t_a, bool noise, double guess,
            double rtol, Method method) {
  Scenario s;  // the paper's set-up
  s.model.mu = mu;
  s.t_a = t_a;
  SynthesisOptions so;
  so.sample_rate = 1000;
  if (noise) {
    so.sigma_current = 0.05;
    so.sensors.counts_per_rev = 1000;
    so.sensors.quantizer = Quantizer::kRound;
    so.seed = 7;
  }
  const SynthesisResult syn = Synthesize(s, {}, so);
  if (!syn.ok) {
    state.SkipWithError(syn.message.c_str());
    ++g_failures;
    return;
  }
  Experiment x;
  x.scenario = s;
  x.trace = syn.trace;
  x.sigma_current = noise ? 0.05 : 1e-2;
  x.sigma_angle = noise ? 2.0 * M_PI / 1000.0 / std::sqrt(12.0) : 1e-3;
  FitOptions o;
  o.simulator.method = method;
  o.simulator.rtol = rtol;
  o.threads = 2;
  o.parameters = DefaultFitParameters();
  const double truth[3] = {s.model.mu, s.model.b_m, s.model.k_e};
  for (int k = 0; k < 3; ++k) o.parameters[static_cast<size_t>(k)].initial = truth[k] * guess;
  FitReport r;
  if (!TimedFit(state, x, o, &r)) return;
  double digits = 17.0, worst_z = 0.0;
  for (int k = 0; k < 3; ++k) {
    const ParameterEstimate& p = r.parameters[static_cast<size_t>(k)];
    const double rel = std::fabs(p.estimate / truth[k] - 1.0);
    digits = std::min(digits, rel > 0 ? -std::log10(rel) : 17.0);
    worst_z = std::max(worst_z, std::fabs(p.estimate - truth[k]) / p.std_error);
  }
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["iterations"] = r.iterations;
  state.counters["digits_worst"] = digits;
  if (noise) state.counters["worst_z"] = worst_z;
}

Experiment LabRecording(double t_a) {
  Scenario s;
  s.model.mu = 1.5;
  s.t_a = t_a;
  SynthesisOptions so;
  so.sigma_current = 0.05;
  so.sensors.counts_per_rev = 1000;
  so.sensors.quantizer = Quantizer::kFloor;
  so.sensors.current_offset = 0.03;
  so.sensors.current_gain = 1.02;
  so.sensors.delay = 0.002;
  so.seed = 7;
  const SynthesisResult syn = Synthesize(s, {}, so);
  Experiment x;
  x.scenario = s;
  x.trace = syn.trace;
  x.sigma_current = 0.05;
  x.sensors.counts_per_rev = 1000;
  return x;
}

FitOptions LabOptions(double guess) {
  FitOptions o;
  o.threads = 2;
  o.parameters = DefaultFitParameters();
  const Scenario s;
  const double truth[3] = {1.5, s.model.b_m, s.model.k_e};
  for (int k = 0; k < 3; ++k) o.parameters[static_cast<size_t>(k)].initial = truth[k] * guess;
  return o;
}

void BM_Lab(benchmark::State& state, double t_a, double guess, int starts) {
  const Experiment x = LabRecording(t_a);
  FitOptions o = LabOptions(guess);
  o.starts = starts;
  FitReport r;
  for (auto _ : state) r = Fit({x}, o);
  if (!r.ok) {
    state.SkipWithError(r.message.c_str());
    ++g_failures;
    return;
  }
  const Scenario s;
  const double truth[3] = {1.5, s.model.b_m, s.model.k_e};
  double worst_z = 0.0;
  for (int k = 0; k < 3; ++k) {
    const ParameterEstimate& p = r.parameters[static_cast<size_t>(k)];
    worst_z = std::max(worst_z, std::fabs(p.estimate - truth[k]) / p.std_error);
  }
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["parameters"] = static_cast<double>(r.parameters.size());
  state.counters["worst_z"] = worst_z;
  state.counters["adequate"] = r.adequate ? 1 : 0;
}

// Times CompareModels({x}, o, candidates); counters chosen, simulations
// (all candidates) and sims_<candidate> for each.
void TimeComparison(benchmark::State& state, const Experiment& x, const FitOptions& o,
                    const std::vector<Candidate>& candidates) {
  Comparison c;
  for (auto _ : state) c = CompareModels({x}, o, candidates);
  if (!c.ok) {
    state.SkipWithError(c.message.c_str());
    ++g_failures;
    return;
  }
  state.counters["chosen"] = c.chosen;
  long sims = 0;
  for (const CandidateResult& r : c.candidates) {
    sims += r.report.simulations;
    state.counters["sims_" + r.candidate.name] = static_cast<double>(r.report.simulations);
  }
  state.counters["simulations"] = static_cast<double>(sims);
}

void BM_Compare(benchmark::State& state, double t_a) {
  const Experiment x = LabRecording(t_a);
  const FitOptions o = LabOptions(2.0);
  const std::vector<Candidate> candidates = {
      {"default", {}, {}},
      {"static", {"mu_static"}, {}},
      {"no_delay", {}, {"delay"}},
      {"no_sensors", {}, {"current_offset", "current_gain", "delay", "angle_offset"}}};
  TimeComparison(state, x, o, candidates);
}

// A corpus recording (t,current,angle,voltage), or an empty trace.
Trace ReadCorpus(const std::string& name) {
  const char* dir = std::getenv("STICKSLIP_REFERENCE_CORPUS");
  std::ifstream in(std::string(dir != nullptr ? dir : "build/reference_corpus") + "/" + name +
                   ".csv");
  Trace t;
  std::string line;
  if (!std::getline(in, line)) return t;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string field;
    std::vector<double> v;
    while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
    if (v.size() < 3) continue;
    t.t.push_back(v[0]);
    t.current.push_back(v[1]);
    t.angle.push_back(v[2]);
  }
  return t;
}

void BM_FitCorpus(benchmark::State& state, const std::string& name, bool multiple,
                  double mu_guess, bool profile, Method method) {
  // The corpus' truth (tests/reference/README.md, manifest.json): the
  // paper's set-up, sine 4 + 4 sin 30t, from rest at pi/2.
  const bool exact = name.rfind("exact", 0) == 0;
  const double mu = name.find("mu06") != std::string::npos ? 0.6 : 2.5;
  Experiment x;
  x.scenario.model.mu = mu;
  x.trace = ReadCorpus(name);
  if (x.trace.t.empty()) {
    state.SkipWithError("no corpus: run `ctest -R reference_corpus_build` or set "
                        "STICKSLIP_REFERENCE_CORPUS");
    ++g_failures;
    return;
  }
  const bool encoder = name.find("encoder") != std::string::npos;
  if (encoder) {
    // What the lab knows of its encoder (manifest "known"): 1000 counts,
    // floor; the fit then weighs each run of identical readings as one.
    x.sensors.counts_per_rev = 1000;
    x.sensors.quantizer = Quantizer::kFloor;
  }
  x.sigma_current = exact ? 1e-2 : 0.05;
  x.sigma_angle = exact ? 1e-3 : (encoder ? 0.0 : 2e-3);  // encoder: its quantisation alone
  FitOptions o;
  o.threads = 2;
  o.simulator.method = method;
  o.method = multiple ? FitMethod::kMultipleShooting : FitMethod::kSingleShooting;
  o.parameters = DefaultFitParameters();
  const double truth[3] = {mu, x.scenario.model.b_m, x.scenario.model.k_e};
  o.parameters[0].initial = mu * mu_guess;
  if (profile) o.profile.parameters = {"mu", "b_m", "k_e"};
  FitReport r;
  if (!TimedFit(state, x, o, &r)) return;
  double digits = 17.0, worst_z = 0.0;
  int covered = 0;
  for (int k = 0; k < 3; ++k) {
    const ParameterEstimate& p = r.parameters[static_cast<size_t>(k)];
    const double rel = std::fabs(p.estimate / truth[k] - 1.0);
    digits = std::min(digits, rel > 0 ? -std::log10(rel) : 17.0);
    worst_z = std::max(worst_z, std::fabs(p.estimate - truth[k]) / p.std_error);
    if (profile) {
      const ParameterProfile& q = r.profiles[static_cast<size_t>(k)];
      covered += !q.low_open && !q.high_open && q.ci95_low <= truth[k] && truth[k] <= q.ci95_high;
    }
  }
  state.counters["windows"] = r.shooting.windows;
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters[exact ? "digits_worst" : "worst_z"] = exact ? digits : worst_z;
  state.counters["identifiable"] = r.identifiable;
  state.counters["adequate"] = r.adequate;
  state.counters["start_search"] = r.start_search.triggered;
  if (profile) state.counters["covered"] = covered;
}

void RegisterCorpus() {
  struct Case {
    const char* name;
    bool multiple;
    double guess;
    bool profile;
  };
  const Case cases[] = {
      {"chaos_mu25_10s_gauss_s1", true, 1.0, true},  {"chaos_mu25_10s_gauss_s1", true, 1.3, true},
      {"chaos_mu25_20s_gauss_s1", true, 1.0, true},  {"chaos_mu25_20s_gauss_s1", true, 1.3, true},
      {"chaos_mu25_10s_encoder_s1", true, 1.0, true}, {"chaos_mu25_20s_encoder_s1", true, 1.3, true},
      {"chaos_mu25_10s_gauss_s1", false, 1.0, false}, {"exact_mu25_10s", true, 1.05, false},
      {"exact_mu25_10s", false, 1.05, false},         {"exact_mu06_10s", true, 1.2, false},
  };
  for (const Case& c : cases) {
    char name[160];
    std::snprintf(name, sizeof name, "FitCorpus/%s/method:%s/mu_guess:%g%s", c.name,
                  c.multiple ? "ms" : "ss", c.guess, c.profile ? "/profile" : "");
    benchmark::RegisterBenchmark(name, [c](benchmark::State& st) {
      BM_FitCorpus(st, c.name, c.multiple, c.guess, c.profile, SimulatorOptions{}.method);
    })->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  }
  // The multiple-shooting fit of the 10 s chaotic record with dop853 (the
  // Runge-Kutta method), to compare in one batch.
  benchmark::RegisterBenchmark(
      "FitCorpus/chaos_mu25_10s_gauss_s1/method:ms/mu_guess:1/profile/solver:dop853",
      [](benchmark::State& st) {
        BM_FitCorpus(st, "chaos_mu25_10s_gauss_s1", true, 1.0, true, Method::kDop853);
      })->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
}

// The first job a lab user writes (tests/cli/lab_default_test.cc) on a
// corpus record: the default method, the default nuisances, what the lab
// knows of its sensors, guesses mu 1.2, b_m 1.2e-4, k_e 0.065; 2 threads.
struct FirstJobCase {
  const char* name;
  double mu;                // the record's truth (manifest.json)
  long counts_per_rev;      // 0: Gaussian angle of 2 mrad
  Quantizer quantizer;
  int starts;
};

void BM_FirstJob(benchmark::State& state, const FirstJobCase& c) {
  Experiment x;
  x.trace = ReadCorpus(c.name);
  if (x.trace.t.empty()) {
    state.SkipWithError("no corpus: run `ctest -R reference_corpus_build` or set "
                        "STICKSLIP_REFERENCE_CORPUS");
    ++g_failures;
    return;
  }
  x.sigma_current = 0.05;
  x.sensors.counts_per_rev = c.counts_per_rev;
  x.sensors.quantizer = c.quantizer;
  x.sigma_angle = c.counts_per_rev > 0 ? 0.0 : 2e-3;
  FitOptions o;
  o.threads = 2;
  o.starts = c.starts;
  o.parameters = DefaultFitParameters();
  const double guess[3] = {1.2, 1.2e-4, 0.065};
  for (int k = 0; k < 3; ++k) o.parameters[static_cast<size_t>(k)].initial = guess[k];
  FitReport r;
  if (!TimedFit(state, x, o, &r)) return;
  const Scenario s;
  const double truth[3] = {c.mu, s.model.b_m, s.model.k_e};
  double worst_z = 0.0;
  for (int k = 0; k < 3; ++k) {
    const ParameterEstimate& p = r.parameters[static_cast<size_t>(k)];
    worst_z = std::max(worst_z, std::fabs(p.estimate - truth[k]) / p.std_error);
  }
  state.counters["multiple_shooting"] = r.method == FitMethod::kMultipleShooting;
  state.counters["simulations"] = static_cast<double>(r.simulations);
  state.counters["worst_z"] = worst_z;
  state.counters["adequate"] = r.adequate;
}

void BM_Compare3(benchmark::State& state) {
  // Three candidates a lab user compares on a 10 s record of the corpus'
  // mu = 1.1 (chaotic): the default model, + mu_static, + c_v.
  Experiment x;
  x.trace = ReadCorpus("cov_mu11_10s_s1");
  if (x.trace.t.empty()) {
    state.SkipWithError("no corpus");
    ++g_failures;
    return;
  }
  x.sigma_current = 0.05;
  x.sigma_angle = 2e-3;
  FitOptions o;
  o.threads = 2;
  o.parameters = DefaultFitParameters();
  const double guess[3] = {1.2, 1.2e-4, 0.065};
  for (int k = 0; k < 3; ++k) o.parameters[static_cast<size_t>(k)].initial = guess[k];
  const std::vector<Candidate> candidates = {
      {"default", {}, {}}, {"static", {"mu_static"}, {}}, {"viscous", {"c_v"}, {}}};
  TimeComparison(state, x, o, candidates);
}

void RegisterFirstJob() {
  const FirstJobCase cases[] = {
      {"base_s1", 1.5, 0, Quantizer::kFloor, 1},
      {"base_s1", 1.5, 0, Quantizer::kFloor, 8},
      {"a_encoder_s1", 1.5, 1000, Quantizer::kFloor, 1},
      {"k_mu11_encoder_spikes_s1", 1.1, 1000, Quantizer::kFloor, 1},
      {"cov_mu11_10s_s1", 1.1, 0, Quantizer::kFloor, 1},
      {"cov_mu25_10s_s1", 2.5, 0, Quantizer::kFloor, 1},
      {"m_mu18_encoder2048_round_s1", 1.8, 2048, Quantizer::kRound, 1},
      {"n_mu11_20s_s1", 1.1, 0, Quantizer::kFloor, 1},
      {"o_mu08_100hz_s1", 0.8, 0, Quantizer::kFloor, 1},
  };
  for (const FirstJobCase& c : cases) {
    char name[160];
    std::snprintf(name, sizeof name, "FirstJob/%s/starts:%d", c.name, c.starts);
    benchmark::RegisterBenchmark(name, [c](benchmark::State& st) { BM_FirstJob(st, c); })
        ->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  }
  benchmark::RegisterBenchmark("Compare3/cov_mu11_10s_s1", BM_Compare3)
      ->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
}

void Register() {
  for (double guess : {2.0, 0.5}) {
    for (double t : {10.0, 1.0}) {
      char name[64];
      std::snprintf(name, sizeof name, "Lab/trace_s:%g/guess:%g", t, guess);
      benchmark::RegisterBenchmark(name, [t, guess](benchmark::State& st) {
        BM_Lab(st, t, guess, 1);
      })->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
    }
  }
  benchmark::RegisterBenchmark("Lab/trace_s:10/guess:2/starts:8", [](benchmark::State& st) {
    BM_Lab(st, 10.0, 2.0, 8);
  })->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  for (double t : {10.0, 1.0}) {
    char name[64];
    std::snprintf(name, sizeof name, "Compare/trace_s:%g", t);
    benchmark::RegisterBenchmark(name, [t](benchmark::State& st) { BM_Compare(st, t); })
        ->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  }
  struct Case {
    double mu, t_a;
    int noise;
    double guess, rtol;
  };
  const Case cases[] = {
      {1.5, 10, 1, 2.0, 1e-10}, {1.5, 10, 1, 0.5, 1e-10}, {1.5, 10, 0, 2.0, 1e-10},
      {1.5, 10, 0, 0.5, 1e-10}, {1.5, 10, 1, 2.0, 1e-8},  {1.5, 10, 1, 0.5, 1e-8},
      {1.5, 10, 0, 2.0, 1e-8},  {1.0, 10, 1, 2.0, 1e-10},
      {1.5, 1, 1, 2.0, 1e-10},  {1.5, 1, 0, 0.5, 1e-10},
  };
  for (const Case& c : cases) {
    char name[128];
    std::snprintf(name, sizeof name, "Fit/mu:%g/trace_s:%g/noise:%d/guess:%g/rtol:%g", c.mu, c.t_a,
                  c.noise, c.guess, c.rtol);
    benchmark::RegisterBenchmark(name, [c](benchmark::State& st) {
      BM_Fit(st, c.mu, c.t_a, c.noise != 0, c.guess, c.rtol, SimulatorOptions{}.method);
    })->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  }
  // The default fit of a 10 s record with dop853 (the Runge-Kutta
  // method), to compare in one batch.
  benchmark::RegisterBenchmark("Fit/mu:1.5/trace_s:10/noise:1/guess:2/rtol:1e-10/solver:dop853",
                               [](benchmark::State& st) {
                                 BM_Fit(st, 1.5, 10.0, true, 2.0, 1e-10, Method::kDop853);
                               })
      ->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
}

}  // namespace
}  // namespace stickslip::identify

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  stickslip::identify::Register();
  stickslip::identify::RegisterCorpus();
  stickslip::identify::RegisterFirstJob();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return stickslip::identify::g_failures.load() == 0 ? 0 : 1;
}
