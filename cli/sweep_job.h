// cli/sweep_job.h — the "sweep" job: stick time over a 1-D list or range, or
// a 2-D grid, of named scalar parameters, in parallel threads.
//
// Outputs: result.json, sweep.csv, points.jsonl and sweep.png (stick time
// against the parameter for 1-D, a heat map for 2-D). Finished points are
// appended to DIR.partial/points.jsonl as they complete, so a killed sweep
// started again resumes where it stopped.
#ifndef STICKSLIP_CLI_SWEEP_JOB_H_
#define STICKSLIP_CLI_SWEEP_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind SweepJobKind();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_SWEEP_JOB_H_
