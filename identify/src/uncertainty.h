// identify/src/uncertainty.h — standard errors, correlation, intervals and
// identifiability from the Jacobian at the estimate (see fit.h for the maths).
#ifndef STICKSLIP_IDENTIFY_SRC_UNCERTAINTY_H_
#define STICKSLIP_IDENTIFY_SRC_UNCERTAINTY_H_

#include <vector>

#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

// `jacobian` is row-major n x p (dr/dz, weighted residuals r at z). Fills
// report->parameters (estimate, SE, ci95, identifiability), covariance,
// correlation, singular_values, collinearity_index, identifiable, warnings
// and residual_variance.
void ComputeUncertainty(const std::vector<Slot>& slots, const std::vector<double>& z,
                        const std::vector<double>& residuals,
                        const std::vector<double>& jacobian, const FitOptions& options,
                        FitReport* report);

// The same from any n x p matrix J whose J^T J is the information about z
// (the Jacobian, or a square root of a reduced normal matrix) and a given
// residual variance s2.
void ComputeUncertaintyWith(const std::vector<Slot>& slots, const std::vector<double>& z,
                            const std::vector<double>& jacobian, int n, double s2,
                            const FitOptions& options, FitReport* report);

// Marks "poor" the parameters whose SE from the samples of an earlier
// horizon stage exceeds their final SE by more than
// options.stage_consistency sqrt(N / N_stage) (see
// FitOptions::stage_consistency), with one warning; only when the residual
// variance is > 0.1. `jacobian` is the row-major N x P Jacobian at the
// estimate, at the problem's (full) horizon; report->parameters and
// report->horizons filled.
void CheckStageConsistency(const TraceProblem& problem, const std::vector<double>& jacobian,
                           const FitOptions& options, FitReport* report);

// Standard errors in z from the rows `rows` of the row-major n x p Jacobian,
// scaled by s2: sqrt(diag(s2 (J_rows^T J_rows)^-1)); infinite where singular.
std::vector<double> StandardErrorsZ(const std::vector<double>& jacobian, int n, int p,
                                    const std::vector<int>& rows, double s2);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_UNCERTAINTY_H_
