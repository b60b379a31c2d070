// cli/simulate_job.h — the "simulate" job: one hybrid simulation.
//
// Outputs: result.json, trajectory.csv, events.csv, stick_episodes.csv and
// simulate.png (alpha-dot, c and v against t, stick episodes shaded).
#ifndef STICKSLIP_CLI_SIMULATE_JOB_H_
#define STICKSLIP_CLI_SIMULATE_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind SimulateJobKind();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_SIMULATE_JOB_H_
