// cli/simulate_job.h — the "simulate" job: one hybrid simulation.
//
// Outputs: result.json, trajectory.csv, events.csv, stick_episodes.csv and
// simulate.png (alpha-dot, c and v against t, stick episodes shaded).
#ifndef STICKSLIP_CLI_SIMULATE_JOB_H_
#define STICKSLIP_CLI_SIMULATE_JOB_H_

#include <string>
#include <vector>

#include "job.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"

namespace stickslip::cli {

JobKind SimulateJobKind();
// The JSON Schema of a simulate job's "output" object.
Json SimulateOutputSchema();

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

#endif  // STICKSLIP_CLI_SIMULATE_JOB_H_
