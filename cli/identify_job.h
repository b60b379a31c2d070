// cli/identify_job.h — the "identify" job: fit model parameters to measured
// traces (CSV) with stickslip::identify::Fit.
//
// Outputs: result.json (estimates with std errors and 95% intervals,
// correlation, cost, RMSE per channel, iterations, simulations, wall time,
// termination, every start, warnings), fit.csv (measured vs fitted, and
// residuals; fit_<k>.csv per experiment when there are several) and
// identify.png (both traces and the residuals).
#ifndef STICKSLIP_CLI_IDENTIFY_JOB_H_
#define STICKSLIP_CLI_IDENTIFY_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind IdentifyJobKind();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_IDENTIFY_JOB_H_
