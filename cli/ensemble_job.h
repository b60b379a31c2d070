// cli/ensemble_job.h — the "ensemble" job: N simulations of a scenario whose
// inputs are random (Monte Carlo or randomised quasi-Monte Carlo), and the
// statistics of their stick times, episodes and reversals.
//
// Outputs: result.json, samples.csv, episodes.csv, convergence.csv,
// samples.jsonl and the plots stick_time.png, convergence.png, episodes.png.
// Each finished sample is appended to DIR.partial/samples.jsonl, so a killed
// ensemble started again resumes without losing or repeating samples.
#ifndef STICKSLIP_CLI_ENSEMBLE_JOB_H_
#define STICKSLIP_CLI_ENSEMBLE_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind EnsembleJobKind();
// The JSON Schema of an ensemble job's "output" object.
Json EnsembleOutputSchema();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_ENSEMBLE_JOB_H_
