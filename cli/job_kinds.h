// cli/job_kinds.h — the built-in job kinds (BuiltinJobs, job.h). Each kind
// is one source file that knows its own keys and outputs; a new kind is
// that file, its line here and its line in BuiltinJobs().
#ifndef STICKSLIP_CLI_JOB_KINDS_H_
#define STICKSLIP_CLI_JOB_KINDS_H_

#include <string>
#include <vector>

#include "job.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"

namespace stickslip::cli {

// "simulate" (simulate_job.cc): one hybrid simulation. Outputs:
// result.json, trajectory.csv, events.csv, stick_episodes.csv and
// simulate.png (alpha-dot, c and v against t, stick episodes shaded).
JobKind SimulateJobKind();

// "sweep" (sweep_job.cc): stick time over a 1-D list or range, or a 2-D
// grid, of named scalar parameters, in parallel threads. Outputs:
// result.json, sweep.csv, points.jsonl and sweep.png (stick time against the
// parameter for 1-D, a heat map for 2-D). Finished points are appended to
// DIR.partial/points.jsonl as they complete, so a killed sweep started again
// resumes where it stopped.
JobKind SweepJobKind();

// "ensemble" (ensemble_job.cc): N simulations of a scenario whose inputs
// are random (Monte Carlo or randomised quasi-Monte Carlo), and the
// statistics of their stick times, episodes and reversals. Outputs:
// result.json, samples.csv, episodes.csv, convergence.csv, samples.jsonl and
// the plots stick_time.png, convergence.png, episodes.png. Each finished
// sample is appended to DIR.partial/samples.jsonl, so a killed ensemble
// started again resumes without losing or repeating samples.
JobKind EnsembleJobKind();

// "synthesize" (synthesize_job.cc): a trace as the rig would record it
// (simulation + sampling + noise + encoder quantisation), written as
// trace.csv with a sidecar trace.json saying exactly how it was made.
JobKind SynthesizeJobKind();

// "identify" (identify_job.cc): fit model parameters to measured traces
// (CSV) with stickslip::identify::Fit. Outputs: result.json (estimates with
// std errors and 95% intervals, correlation, cost, RMSE per channel,
// iterations, simulations, wall time, termination, every start, warnings),
// fit.csv (measured vs fitted, and residuals; fit_<k>.csv per experiment
// when there are several) and identify.png (both traces and the residuals).
JobKind IdentifyJobKind();

// "optimize" (optimize_job.cc): design the input voltage
// (optimize/design.h) for least stick time or a D-optimal experiment.
// Outputs: result.json ("profile" is exactly a simulate job's "voltage"
// object), history.csv (convergence), best_trajectory.csv, profile.png
// (best v(t) and dalpha/dt with stick episodes shaded) and convergence.png.
JobKind OptimizeJobKind();

// The JSON Schemas of the "output" objects of simulate, ensemble and
// optimize jobs.
Json SimulateOutputSchema();
Json EnsembleOutputSchema();
Json OptimizeOutputSchema();

// What a simulate job computes before it writes anything: for its Run and
// for programs that take the numbers without files (the Python module).
struct SimulateOutcome {
  SimulationResult result;
  bool sensitivity{false};       // the job asked for an estimate ...
  SensitivityEstimate estimate;  // ... and this is it
  double wall_seconds{0.0};      // simulating and estimating
  bool viscous_cart{false};      // the model has c_v > 0: the ledger has its term
  // result.json's "warnings" (a ledger that does not balance).
  std::vector<std::string> result_warnings;
  // The warnings Run prints on stderr, each after "warning: <job file>: ".
  std::vector<std::string> warnings;
};

// What a program may leave out of a simulate job's recording. Recording
// never changes a run's steps or numbers (hybrid_simulator.h); the ledger's
// cost is in docs/performance.md.
struct SimulateRecording {
  bool energy{true};      // the energy ledger (result.json "energy")
  bool trajectory{true};  // the samples of output.sample_interval / every_step
};

// Runs `job`, a parsed simulate job (std::invalid_argument for any other),
// exactly as `stickslip run` does, and writes nothing. Throws RuntimeError
// "stopped: ..." when one of the job's limits is reached or ctx.stop is set.
SimulateOutcome ComputeSimulation(const Job& job, const RunContext& ctx,
                                  const SimulateRecording& recording = {});

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JOB_KINDS_H_
