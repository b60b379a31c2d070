// stickslip/identify/fit.h — fitting model parameters to measured traces:
// Fit() itself.
//
// Contract: Fit(experiments, options) never throws and never changes its
// arguments; bad input gives FitReport::ok == false with a message. Its
// inputs and output are declared in experiment.h (the data and set-up),
// fit_options.h (how to fit; fit_parameter.h, what to fit) and
// fit_report.h (the result); the method it implements:
//
// Weighted nonlinear least squares over the fitted parameters theta
// (single shooting: one simulation per experiment from t = 0):
//
//   minimise  1/2 sum_e sum_ch sum_i rho( ((y_{e,ch}(t_i) - yhat_{e,ch}(t_i; theta)) / sigma_{e,ch})^2 )
//
// where e runs over experiments (each a Scenario and a Trace; the physical
// parameters are shared, initial-state parameters belong to one experiment),
// ch over the recorded channels (current [A], angle [rad]), yhat is the exact
// hybrid simulation sampled at the trace times by dense output, sigma_{e,ch}
// the channel's noise level (given, or estimated) and rho the loss (identity,
// Huber or Cauchy, applied per residual).
//
// Solver: Ceres trust-region (Levenberg–Marquardt, dense QR) with box bounds.
// The Jacobian is a finite difference through the simulator (central by
// default, or Ridders' extrapolation), by estimation::SampledJacobian
// (stickslip/estimation/sampled_jacobian.h): the perturbed simulations run in
// parallel (OpenMP, one HybridSimulator per thread; each perturbation writes
// its own column, so the result does not depend on the thread count).
//
// Fitted coordinates z are of order 1 whatever the unit (b_m ~ 1e-4 and
// mu ~ 1 differ by four orders of magnitude): z = ln theta for the
// parameters that must be positive (l, r, k_e, j_m), z = theta / |theta_0|
// for the others. b_m and mu may be 0, and in log space theta = 0 would be a
// spurious stationary point at z = -inf where the gradient vanishes.
//
// Multimodality. Over a long trace a small error in speed accumulates into
// radians of angle, and the single-shooting cost ripples with many local
// minima. The fit therefore grows the horizon: it fits the samples in
// [0, H_1], continues from that estimate on [0, H_2], ..., up to the whole
// trace (H_k = horizon_start growth^k). Over a short horizon the trajectory
// depends smoothly and almost linearly on theta, and each longer stage starts
// inside the basin of the right minimum.
//
// Long and chaotic records: multiple shooting (method kMultipleShooting,
// stickslip/identify/shooting.h) fits windows with their own start states,
// joined by continuity residuals. Profile-likelihood intervals on request
// (stickslip/identify/profile.h); a start search when the guess puts the
// model in another regime than the data (stickslip/identify/start_search.h).
//
// Uncertainty. At the estimate, J = d(weighted residuals)/dz; the covariance
// of z is s^2 (J^T J)^+, s^2 = 2 cost / (N - P) (the residual variance), by
// SVD of J. Standard errors of theta by the delta method (SE_theta = theta
// SE_z in log space); the 95% interval is z +- 1.96 SE_z mapped back
// (asymmetric, and positive, for log-space parameters). Identifiability is
// judged on J with unit-norm columns: a zero column is a parameter the data do
// not see; a small singular value (collinearity index 1/sigma_min large) is a
// combination they cannot separate, named by its singular vector.
#ifndef STICKSLIP_IDENTIFY_FIT_H_
#define STICKSLIP_IDENTIFY_FIT_H_

#include <vector>

#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"

namespace stickslip::identify {

// Fits. Bad options or experiments give ok == false and a message naming the
// problem (never an exception); a start whose simulation fails is recorded
// in `starts` and skipped.
FitReport Fit(const std::vector<Experiment>& experiments, const FitOptions& options);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_FIT_H_
