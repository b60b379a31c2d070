// identify/src/adequacy.h — whether a fitted model explains the data
// (FitReport::adequate; the tests are stated in ChannelFit and
// docs/identification.md).
#ifndef STICKSLIP_IDENTIFY_SRC_ADEQUACY_H_
#define STICKSLIP_IDENTIFY_SRC_ADEQUACY_H_

#include <vector>

#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

// Fills the adequacy fields of report->channels, report->adequate and, for
// each channel that fails, a warning naming the symptoms and their likely
// causes. Each test fails below options.adequacy_alpha:
//   chi^2 (stated sigma only), Ljung–Box over options.ljung_box_lags and
//   the runs test of the residuals in time order (a run of identical
//   encoder readings one value), the stick-exit test.
// Their null: i.i.d. residuals (chi^2_dof, chi^2_L, N(0, 1)), except on an
// encoder's angle (counts_per_rev > 0). There a correct model's residual is
// the quantisation error of the fitted angle, a deterministic function of
// it that is serially correlated where the angle advances by nearly whole
// counts per sample; the null is the exact quantiser's: 200 replicates of
// the fitted angle (sensed[e].angle less the floor bias) read through the
// quantiser shifted by one stratified sub-count offset each (u_b = q (b +
// U) / 200), with the stated Gaussian noise before it, weighted by their own
// runs (the data's dropped outliers dropped), their chi^2, Q and z computed
// as the data's. The data's runs z is compared with N(mean, sd) of the
// replicates', Q and chi^2 with scaled chi^2 laws (Satterthwaite) of their
// mean (Q: at least L; chi^2: the data's dof, the phase average of each
// sample's error being the stated variance) and sd; every sd is at least
// its i.i.d. value (the replicates vary the phase only, not the fitted
// trajectory's own error). Seeded (a fixed seed per experiment): the same
// residuals give the same verdict on any thread count. Cost O(200 N L)
// per encoder channel of N samples (docs/identification.md, "Adequacy of
// an encoder's angle").
// `r` are the weighted residuals at the estimate (full horizon), `sensed`
// the simulation at the estimate per experiment (its stick exits and, for
// an encoder, its angle); report->parameters and the channels' rmse
// filled. At the problem's full horizon.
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
