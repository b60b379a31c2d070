// cli/optimize_job.h — the "optimize" job: design the input voltage
// (optimize/design.h) for least stick time or a D-optimal experiment.
//
// Outputs: result.json ("profile" is exactly a simulate job's "voltage"
// object), history.csv (convergence), best_trajectory.csv, profile.png
// (best v(t) and dalpha/dt with stick episodes shaded) and convergence.png.
#ifndef STICKSLIP_CLI_OPTIMIZE_JOB_H_
#define STICKSLIP_CLI_OPTIMIZE_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind OptimizeJobKind();

// The JSON Schema of the optimize job's "output" object.
Json OptimizeOutputSchema();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_OPTIMIZE_JOB_H_
