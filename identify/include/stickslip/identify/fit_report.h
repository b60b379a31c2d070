// stickslip/identify/fit_report.h — the result of a fit: the estimates
// with their uncertainty and identifiability, the per-channel adequacy
// tests, the starts, the method chosen and the fitted traces.
//
// Contract: FitReport is what Fit() (fit.h) returns, plain data; ok says a
// best fit exists, IsUsable() that it is also identifiable and adequate.
// Nothing in it refers back to the options or experiments it came from.
#ifndef STICKSLIP_IDENTIFY_FIT_REPORT_H_
#define STICKSLIP_IDENTIFY_FIT_REPORT_H_

#include <limits>
#include <string>
#include <vector>

#include "stickslip/identify/method_choice.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/profile.h"
#include "stickslip/identify/shooting.h"
#include "stickslip/identify/start_search.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {

// The result for one fitted parameter.
struct ParameterEstimate {
  std::string name;       // "mu", or "c0[1]" for experiment 1's c0
  std::string scenario_name;  // "mu", "c0"
  int experiment{-1};     // -1: shared by all experiments
  bool log_space{false};
  double initial{0.0};    // guess of the best start
  double lower{0.0}, upper{0.0};  // bounds used
  double estimate{0.0};
  double std_error{0.0};  // inf when not identifiable
  double ci95_low{0.0}, ci95_high{0.0};
  bool at_bound{false};   // the estimate sits on a bound
  // "ok", "poor" (large SE or in a badly conditioned combination) or
  // "not identifiable" (zero Jacobian column or a null-space direction).
  std::string identifiability{"ok"};
};

struct ChannelFit {
  int experiment{0};
  Channel channel{Channel::kCurrent};
  long samples{0};
  double sigma{0.0};          // weight used in the final fit
  bool sigma_estimated{false};
  long outliers{0};           // samples dropped (FitOptions::outlier_false_alarms)
  double rmse{0.0};           // RMS residual [A] or [rad] (encoder runs counted once)
  // Adequacy of the fit on this channel (see FitReport::adequate). A run of
  // identical encoder readings counts as one observation (weight 1/sqrt(n)
  // on each of its n residuals), so effective_samples <= samples.
  double effective_samples{0.0};
  // chi^2 = sum of squared weighted residuals with the stated sigma, against
  // chi2_dof = effective_samples - P effective_samples / (all of them);
  // chi2_p its upper tail probability (Wilson–Hilferty). NaN when sigma is
  // estimated (the statistic is then chi2_dof by construction).
  double chi2{0.0};
  double chi2_dof{0.0};
  double chi2_p{std::numeric_limits<double>::quiet_NaN()};
  // Ljung–Box Q over lags 1..ljung_box_lags of the weighted residuals in
  // time order (encoder: one value per run), and its chi^2 tail probability.
  double ljung_box{0.0};
  int ljung_box_lags{0};
  double ljung_box_p{1.0};
  // Wald–Wolfowitz runs test on the residuals' signs: z < 0 = too few sign
  // changes (slowly varying, structured residuals); runs_p the lower tail
  // probability of z under the null (standard normal, or the quantiser's).
  double runs_z{0.0};
  double runs_p{0.5};
  // The null distribution of chi^2, Ljung–Box Q and runs z. 0 replicates:
  // i.i.d. residuals (chi^2_dof, chi^2_L, N(0, 1)). An encoder angle
  // (counts_per_rev > 0): the exact quantiser applied to the fitted angle,
  // shifted by null_replicates stratified sub-count offsets (and the stated
  // Gaussian noise before it), whose residuals are serially correlated
  // where the angle advances by nearly whole counts per sample
  // (docs/identification.md, "Encoder records"). The replicates' mean and
  // sd of each statistic, each sd at least its i.i.d. value; chi2_p,
  // ljung_box_p and runs_p are against a chi^2 (Q: scaled chi^2) or normal
  // of those moments (adequacy.h). Defaults: the i.i.d. moments.
  int null_replicates{0};
  double chi2_null_sd{0.0};
  double ljung_box_null_mean{0.0}, ljung_box_null_sd{0.0};
  double runs_z_null_mean{0.0}, runs_z_null_sd{1.0};
  // Mean square of the weighted residuals within stick_window of the
  // simulated stick exits, over the mean square elsewhere, and the tail
  // probability of that ratio (F test); 1 and 1 without stick exits.
  double stick_ratio{1.0};
  double stick_p{1.0};
  bool adequate{true};
};

struct FitReport {
  bool ok{false};                 // a best fit exists (covariance may still warn)
  std::string message{"not run"};
  std::vector<ParameterEstimate> parameters;
  // correlation[i][j] of the estimates (in the fitted coordinates);
  // covariance in physical units (delta method).
  std::vector<std::vector<double>> correlation;
  std::vector<std::vector<double>> covariance;
  double cost{0.0};               // 1/2 sum of squared weighted residuals
  long residuals{0};              // N
  double residual_variance{0.0};  // s^2 = 2 cost / (N - P)
  std::vector<ChannelFit> channels;
  int iterations{0};              // Ceres iterations, all stages, best start
  long simulations{0};            // every simulation run, all starts
  double wall_seconds{0.0};
  std::string termination;        // Ceres termination of the best start's last stage
  std::vector<double> horizons;   // stages [s]
  int best_start{-1};
  std::vector<StartReport> starts;
  FitMethod method{FitMethod::kSingleShooting};  // the method of the estimate
  MethodChoice method_choice;
  ShootingReport shooting;                // multiple shooting only
  std::vector<ParameterProfile> profiles;  // FitOptions::profile, in its order
  StartSearchReport start_search;
  // Identifiability of the Jacobian at the estimate (unit-norm columns).
  std::vector<double> singular_values;
  double collinearity_index{0.0};  // 1 / smallest singular value
  bool identifiable{false};        // every parameter "ok"
  // Single shooting: the SEs from shorter horizons shrink faster than the
  // data explain (FitOptions::stage_consistency; the symptom of a chaotic
  // record), and the parameters concerned are "poor".
  bool se_shrink_too_fast{false};
  // Whether the model explains the data: on every channel, the chi^2 test
  // against a stated sigma, the Ljung–Box and runs tests of residual
  // structure and the stick-exit test pass at FitOptions::adequacy_alpha.
  // When false, a warning names the failing tests and the likely causes.
  bool adequate{false};
  std::vector<std::string> warnings;
  // What the fit decided by itself (an estimated initial state, a smoothed
  // voltage, a time origin, a start search), one line each.
  std::vector<std::string> notes;
  // The simulation at the estimate, at the trace times, per experiment
  // (current and angle filled for every sample; voltage too).
  std::vector<Trace> fitted;

  // A few lines: estimates with SE, cost, warnings.
  std::string BriefReport() const;
  bool IsUsable() const { return ok && identifiable && adequate; }
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_FIT_REPORT_H_
