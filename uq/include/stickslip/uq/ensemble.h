// stickslip/uq/ensemble.h — an ensemble of simulations of one scenario whose
// inputs are random, as a pure function of (problem, sample index).
//
// Sample k of an EnsembleProblem draws its inputs from its own streams and
// runs one simulation; RunSample(problem, k, simulator) returns the same
// SampleRecord whichever thread, process or simulator computes it, and in
// whatever order the samples are computed. A runner (a thread pool here, the
// processes of a distributed run elsewhere) hands out index ranges; results
// are plain records a caller can serialise and journal.
//
// Inputs of sample k:
//   method mc:  parameter j is Quantile(u_j), u_j the j-th uniform of the
//               counter stream (seed, k, kInputStream) (random_stream.h).
//   method qmc: replicate r = k mod R, point i = k div R of the randomised
//               QMC sequence of replicate r (qmc.h): parameter j is
//               Quantile of coordinate j of point i. Interleaving the
//               replicates makes every prefix of complete rounds of R
//               samples an estimate with an error bar.
// A random friction field (random_field.h), if active, replaces the base
// scenario's friction coefficients in every sample.
// Everything not listed as random is the base scenario's.
#ifndef STICKSLIP_UQ_ENSEMBLE_H_
#define STICKSLIP_UQ_ENSEMBLE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/scenario.h"
#include "stickslip/simulator_pool.h"
#include "stickslip/uq/distribution.h"
#include "stickslip/uq/qmc.h"
#include "stickslip/uq/random_field.h"

namespace stickslip::uq {

enum class SamplingMethod { kMonteCarlo, kQuasiMonteCarlo };
const char* SamplingMethodName(SamplingMethod m);  // "mc", "qmc"
bool ParseSamplingMethod(const std::string& name, SamplingMethod* m);

// Stream ids of a sample's counter streams (CounterStream(seed, k, id)).
constexpr std::uint64_t kInputStream = 1;  // the scalar inputs under mc

// One random scalar: any name Scenario::Set accepts for the base scenario
// (model parameters, voltage scalars, alpha0, omega0, c0, t_a).
struct RandomParameter {
  std::string name;
  Distribution distribution;
};

struct EnsembleDesign {
  long samples{1000};      // N, >= 1: sample indices 0 .. N - 1
  std::uint64_t seed{1};   // any value; the same seed gives the same inputs
  SamplingMethod method{SamplingMethod::kMonteCarlo};
  QmcSequence sequence{QmcSequence::kSobol};  // qmc only
  // qmc: R >= 2 independently randomised replicates, N a multiple of R
  // (each replicate has N / R points). mc: 1 (no replicates).
  int replicates{1};
};

struct EnsembleProblem {
  Scenario base;
  SimulatorOptions solver;
  std::vector<RandomParameter> parameters;  // distinct names, in this order
  RandomFrictionField friction_field;       // inactive by default
  EnsembleDesign design;

  // The base scenario and solver valid; every name known and listed once;
  // every distribution valid; every draw a valid scenario (checked at the
  // extreme draws, Quantile(kSmallestU) and Quantile(kLargestU), which bound
  // all draws because validity bounds are intervals); the design's numbers
  // in range; an active friction_field valid (random_field.h) for the
  // smallest d of any sample, and no random parameter naming a friction
  // coefficient it replaces (mu, mu_static, mu_K, mu_static_K). Else writes
  // a "where = value: reason" message to *error, where = "samples",
  // "replicates", "parameters.<name>[.<key>]", "friction_field.<key>".
  bool IsValid(std::string* error) const;
  // The replicate of sample `index`: index mod R under qmc, 0 under mc.
  int Replicate(long index) const;
};

// The names of a sample's inputs, in the order of SampleRecord::inputs: the
// random parameters', then with an active friction_field
// "friction_field.breakpoints" (their number) and "friction_field.mu_mean"
// (the length-weighted mean of mu over the rail, MeanKinetic).
std::vector<std::string> InputNames(const EnsembleProblem& problem);

// The scenario of sample `index` and its drawn values (InputNames, in order).
Scenario SampleScenario(const EnsembleProblem& problem, long index,
                        std::vector<double>* values);

// One stick episode of a sample: [start, end] [s] and where the cart stood,
// x = d cos(alpha*) [m] (the scotch yoke's cart position on the rail [-d, d]).
struct EpisodeRecord {
  double start{0.0}, end{0.0}, position{0.0};
};

struct SampleRecord {
  long index{0};
  int replicate{0};
  std::vector<double> inputs;  // the drawn values, one per InputNames entry
  bool ok{false};              // the simulation ran to t_a
  std::string message;         // the simulator's message
  double stick_time{0.0};      // total stick time in [0, t_a] [s]
  int episodes{0};             // number of stick episodes
  int reversals{0};            // number of direction reversals
  long steps{0};               // integrator steps
  std::vector<EpisodeRecord> episode_list;  // every stick episode, in time order
};

// Draws the inputs of sample `index` (0 <= index < samples) and simulates.
// A valid problem never throws; a failed simulation is a record with ok false.
SampleRecord RunSample(const EnsembleProblem& problem, long index, HybridSimulator& simulator);

// Runs the samples with index in [begin, end) that `skip` does not reject
// (skip may be empty), on the pool's threads. `on_record` is called once per
// finished sample, never concurrently, in completion order. Once `cancel`
// (may be nullptr) is true no further sample starts. Exceptions thrown by
// on_record are rethrown after the running samples finish.
void RunSamples(const EnsembleProblem& problem, long begin, long end,
                const std::function<bool(long)>& skip, SimulatorPool& pool,
                const std::function<void(const SampleRecord&)>& on_record,
                const std::atomic<bool>* cancel = nullptr);

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_ENSEMBLE_H_
