// identify/src/adequacy.h — whether a fitted model explains the data
// (FitReport::adequate; the tests are stated in ChannelFit and
// docs/identification.md).
#ifndef STICKSLIP_IDENTIFY_SRC_ADEQUACY_H_
#define STICKSLIP_IDENTIFY_SRC_ADEQUACY_H_

#include <vector>

#include "stickslip/identify/fit.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

// Fills the adequacy fields of report->channels, report->adequate and, for
// each channel that fails, a warning naming the symptoms and their likely
// causes. `r` are the weighted residuals at the estimate (full horizon),
// `sensed` the simulation at the estimate per experiment (for its stick
// exits); report->parameters filled. At the problem's full horizon.
void AssessAdequacy(const TraceProblem& problem, const std::vector<double>& r,
                    const std::vector<Sensed>& sensed, const FitOptions& options,
                    FitReport* report);

// The same from the experiments and the number of fitted coordinates P,
// with r laid out as TraceProblem's at the full horizon (experiment by
// experiment, channel by channel, every sample): what multiple shooting
// assembles from its windows.
void AssessAdequacy(const std::vector<ExperimentData>& experiments, int p,
                    const std::vector<double>& r, const std::vector<Sensed>& sensed,
                    const FitOptions& options, FitReport* report);

// Upper tail probability of a chi^2 variable with nu degrees of freedom at
// x (Wilson–Hilferty's normal approximation; relative error of the tail
// below 1e-2 for nu >= 10 down to p ~ 1e-6).
double ChiSquareTail(double x, double nu);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_ADEQUACY_H_
