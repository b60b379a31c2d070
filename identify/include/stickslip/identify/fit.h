// stickslip/identify/fit.h — fitting model parameters to measured traces.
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

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/start_design.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/identify/profile.h"
#include "stickslip/identify/shooting.h"
#include "stickslip/identify/start_search.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {

// How an encoder turns the angle into a count: floor (a counter that
// changes at each edge it passes, reading <= angle) or round (the nearest
// edge).
enum class Quantizer { kFloor, kRound };
const char* QuantizerName(Quantizer q);  // "floor", "round"

// The sensors between the rig's state and the recorded channels of one
// experiment (the measurement model). With s_i = t_i - time origin:
//   current_i = current_gain c(s_i - delay) + current_offset + noise     [A]
//   angle_i   = Q(alpha(s_i - delay) + angle_offset + noise)            [rad]
// Q is the encoder (q floor(x / q) or q round(x / q), q = 2 pi /
// counts_per_rev), or the identity without one. The delay is that of the
// sensed channels behind the voltage (its column, or scenario.voltage),
// fractional in samples. With a stated start (the rig at rest until the
// origin) the simulation starts at the origin and before it (s_i - delay <
// 0) the sensors show the initial state; with an estimated start (the
// record begins mid-motion) the initial state is the one the first sample
// shows, samples are simulated at s_i and the voltage is delayed instead,
// v(s - delay). The four numbers are fittable under these names
// (per experiment); the values here are the fixed values, or the initial
// guesses of a fit.
struct SensorModel {
  long counts_per_rev{0};  // >= 0; 0 = no encoder (angle read exactly + noise)
  Quantizer quantizer{Quantizer::kFloor};
  double current_gain{1.0};    // > 0
  double current_offset{0.0};  // [A]
  double angle_offset{0.0};    // [rad]
  double delay{0.0};           // [s], |delay| below the record's duration

  double quantum() const;  // q [rad]; 0 without an encoder
  bool IsValid(double duration, std::string* error) const;
  // Named access: "current_gain", "current_offset", "angle_offset", "delay".
  bool Get(const std::string& name, double* value) const;
  bool Set(const std::string& name, double value);
};
// The names SensorModel::Get takes.
const std::vector<std::string>& SensorParameterNames();

// The state at the time origin.
//   kGiven     scenario.initial as stated;
//   kEstimate  alpha0, omega0, c0 fitted, initialised from the first
//              samples (angle and speed from a cubic through the first
//              20 ms of angle, current from the first three samples);
//   kAuto      kEstimate when the record does not start at rest in the
//              stated state: its initial speed (from that cubic) exceeds
//              1 rad/s and 5 of its standard errors (moving: alpha0,
//              omega0, c0 fitted), or its first angle is more than 5 noise
//              levels plus a count from alpha0 (at rest elsewhere: alpha0
//              and c0 fitted, omega0 = 0, so that the simulator decides
//              stick or slip at the start); otherwise kGiven.
enum class StartState { kAuto, kGiven, kEstimate };
const char* StartStateName(StartState s);  // "auto", "given", "estimate"

// What the recorded voltage column drives the simulation with.
//   kRaw     piecewise-linear through the samples as recorded;
//   kSmooth  a Fourier series fitted to the column (errors in variables:
//            the noise of a raw column drives the model's current, see
//            FitRecordedVoltage);
//   kAuto    kSmooth when the column's noise (second differences) injects
//            more than 0.2 sigma_current into the current (sigma_v / r),
//            kRaw otherwise.
enum class VoltageInput { kAuto, kRaw, kSmooth };
const char* VoltageInputName(VoltageInput v);  // "auto", "raw", "smooth"

// One experiment: the fixed set-up (model values of the parameters that are
// not fitted, voltage, initial state) and what was measured.
struct Experiment {
  std::string name;        // for reports; "" = "experiment <index>"
  Scenario scenario;       // t_a is ignored: the trace's horizon is used
  Trace trace;
  // The trace time that is the simulation's t = 0 (the voltage's clock and
  // the initial state's time); NaN = the first sample's time.
  double time_origin{std::numeric_limits<double>::quiet_NaN()};
  SensorModel sensors;
  StartState start{StartState::kAuto};
  // Drive the simulation with the trace's voltage channel instead of
  // scenario.voltage (see VoltageInput).
  bool use_recorded_voltage{false};
  VoltageInput voltage_input{VoltageInput::kAuto};
  bool use_current{true};  // fit the current channel if recorded
  bool use_angle{true};    // fit the angle channel if recorded
  // Noise level per channel [A], [rad]; 0 = estimate (see FitOptions::sigma).
  double sigma_current{0.0};
  double sigma_angle{0.0};
};

enum class Space { kAuto, kLinear, kLog };

// One fitted scalar: any name Scenario::Set accepts except t_a (model
// parameters, voltage scalars, alpha0, omega0, c0) or a sensor name
// (SensorParameterNames). Initial-state, voltage and sensor names are per
// experiment: each experiment gets its own copy, reported as "c0" with one
// experiment and "c0[k]" with several.
struct FitParameter {
  std::string name;
  // Per-experiment names: -1 = a copy for every experiment, k = experiment
  // k only. Model parameters: -1.
  int experiment{-1};
  // Linear space: the unit of z = x / scale; NaN = |initial| (1 if 0).
  double scale{std::numeric_limits<double>::quiet_NaN()};
  // Initial guess; NaN = the experiment's scenario value (for c0 without a
  // value: v(0)/r).
  double initial{std::numeric_limits<double>::quiet_NaN()};
  // Bounds; -inf/+inf = none. The parameter table's bounds (ModelParameterTable)
  // are always added (e.g. mu >= 0; in log space > 0).
  double lower{-std::numeric_limits<double>::infinity()};
  double upper{std::numeric_limits<double>::infinity()};
  // kAuto: log space for the model parameters that must be > 0 (l, r, k_e,
  // j_m, stribeck_exponent); scaled linear space z = x / |initial| for
  // everything else (b_m, mu, m, d, g, mu_static, c_v, v_stribeck and a
  // friction field's mu_K, mu_static_K may be 0; voltage and initial-state
  // names).
  Space space{Space::kAuto};
};

// kForward, kCentral, kRidders; kHalton, kLatinHypercube (the shared
// estimation layer's enums).
using Derivative = estimation::Difference;
using StartDesign = estimation::StartDesign;
using estimation::StartDesignName;         // "halton", "lhs"
enum class Loss { kNone, kHuber, kCauchy };
const char* DerivativeName(Derivative d);  // "forward", "central", "ridders"
const char* LossName(Loss l);              // "none", "huber", "cauchy"

// One Ceres iteration of one solve, for FitOptions::progress.
struct FitProgress {
  int start{0};         // index of the start (FitReport::starts)
  int stage{0};         // growing-horizon stage, 0-based; -1: the re-weighted solve
  double horizon{0.0};  // [s] of the stage
  int iteration{0};     // Ceres iteration within the solve, 0 = its start point
  double cost{0.0};     // Ceres' cost there: 1/2 sum of the (robustified) squared
                        // weighted residuals of the stage's samples
};

// How the method was chosen (FitOptions::method kAuto), and the
// predictability check of single shooting.
//
// A record is predictable for single shooting when a perturbation of the
// simulated trajectory grows at most e^max_growth-fold over it: growth
// Lambda = lambda T, lambda the finite-time Lyapunov exponent of the
// simulation over the record from its start (stickslip/sensitivity.h,
// EstimateLyapunov with no transient: a chaotic transient counts), T the
// record's length; the largest over the experiments. kAuto fits by single
// shooting and checks Lambda at the estimate of every growing-horizon
// stage of at least 0.25 s, and at the final estimate (with the
// stage-consistency test of the SEs): once beyond the bound, the fit is
// redone by multiple shooting from the estimate checked. An inadequate
// single-shooting fit of a record with Lambda > 1 (perturbations grow:
// the cost ripples) is redone by multiple shooting from the guess. A forced single shooting whose
// estimate is beyond it keeps its estimate but reports its parameters
// "poor", identifiable and adequate false, and a warning with the remedy.
struct MethodChoice {
  FitMethod requested{FitMethod::kAuto};
  bool checked{false};            // Lambda was estimated
  double lyapunov_exponent{0.0};  // lambda [1/s] of the experiment with the largest growth
  double growth{0.0};             // Lambda = lambda T there
  double record_length{0.0};      // T [s] there
  // Where the check was made: "stage" (a single-shooting stage's estimate,
  // fitted to the first `horizon` seconds) or "estimate" (the final one).
  std::string at;
  double horizon{0.0};            // [s] of data behind the checked estimate
  std::string reason;             // one line: what was chosen and why
};

// One growing-horizon stage of one start.
struct StageReport {
  double horizon{0.0};   // [s]
  int iterations{0};
  long simulations{0};
  double cost{0.0};      // final cost of the stage
  double wall_seconds{0.0};
};

struct StartReport {
  int index{0};
  bool from_initial_guess{false};
  std::vector<double> initial;  // per parameter, physical units
  bool ok{false};
  std::string message;          // why it failed, or Ceres' termination
  std::vector<double> estimate; // per parameter
  double cost{0.0};             // final cost at the full horizon
  int iterations{0};
  long simulations{0};
  double wall_seconds{0.0};
  std::vector<StageReport> stages;
  // FitOptions::method kAuto: the start stopped after a stage whose
  // estimate put the record beyond the predictability bound (`check`);
  // `estimate` is that stage's.
  bool unpredictable{false};
  MethodChoice check;
  // FitOptions::screen_starts: stopped after the screening stages (`cost`
  // and `estimate` are those of the last stage run).
  bool screened_out{false};
};

// One start of a multi-start fit as FitOptions::run_starts hands it back:
// the start's report and its estimate in the fitted coordinates z (ln theta
// in log space, theta / |theta_0| in linear space; fit.h above), the exact
// doubles the fit continues from when this start is the best. Plain data:
// a runner may carry it between processes if every double arrives bit for
// bit (NaN and infinities included).
struct StartOutcome {
  StartReport report;        // report.index: the start's index
  std::vector<double> z;     // per fitted parameter, in FitReport::parameters' order
};

// Fits start `index` (0 <= index < n) through every horizon stage and
// returns its outcome. Within one Fit() call it is a pure function of the
// index: the same outcome whichever starts ran before it, on whichever
// process runs the same Fit() (same experiments and options).
using StartFitter = std::function<StartOutcome(int index)>;
// Runs the n starts of a fit: calls fit_one(i) for every i in [0, n), in
// any order (never two calls at once), and stores outcome i at
// (*outcomes)[i] (*outcomes holds n default outcomes on entry). Returns
// true when all n are stored. False: the outcomes are not here (a process
// that only computes starts for another one); Fit() then stops and returns
// ok == false, message "stopped: the starts' outcomes were not returned".
using StartRunner = std::function<bool(int n, const StartFitter& fit_one,
                                       std::vector<StartOutcome>* outcomes)>;

struct FitOptions {
  // Fitted parameters; empty = mu, b_m, k_e with the scenario values as guesses.
  std::vector<FitParameter> parameters;
  // Nuisance parameters added to `parameters` per experiment unless listed
  // there or in `fixed` (with the experiment's SensorModel values as guesses):
  // current_offset and current_gain (current channel fitted; the gain is
  // told from k_e through the fixed r: the current at rest is v / r),
  // delay (bounded to 20 ms or half the record), angle_offset (angle
  // channel fitted and the initial angle not estimated: with alpha0 fitted
  // too, the two are separated only by the sin(alpha) of the dynamics).
  // Plus the initial state of every experiment whose StartState resolves
  // to estimate (alpha0, omega0, c0).
  bool sensor_parameters{true};
  // Names never added automatically (their value stays the experiment's).
  std::vector<std::string> fixed;

  // Single shooting (the growing horizon below), multiple shooting
  // (`shooting`; initial-state names alpha0, omega0, c0 cannot be fitted
  // parameters there: every window's start state is fitted), or kAuto: the
  // fit chooses (MethodChoice).
  FitMethod method{FitMethod::kAuto};
  // Predictability bound of single shooting: the largest natural log of a
  // perturbation's growth over a record, Lambda = lambda T (lambda the
  // finite-time Lyapunov exponent along the record's simulation), at which
  // single shooting's estimate and standard errors are trusted. > 0.
  // Measured with noisy records (docs/identification.md, "Choosing the
  // method"): single shooting's intervals covered the truth up to Lambda =
  // 5-10 and missed it from 8-12 on.
  double max_growth{6.0};
  MultipleShootingOptions shooting;
  ProfileOptions profile;           // profile-likelihood intervals
  StartSearchOptions start_search;  // guesses in another regime than the data

  // How every residual evaluation is integrated (what is recorded is the
  // fit's business: the trace times only).
  SimulatorOptions simulator;

  // Finite differences, in the fitted coordinate z (ln theta in log space):
  // step h = relative_step (log space: a relative change of theta), or
  // relative_step max(|z|, 1) in linear space (z = x / |initial|, so this is
  // a relative change too) until calibrated (step_target). Central
  // differences have truncation error ~h^2 and integration-noise error
  // ~rtol/h; forward differences ~h + rtol/h. At a bound a one-sided
  // difference is used.
  Derivative derivative{Derivative::kCentral};
  double relative_step{1e-5};
  // Step calibration (central and forward): at the first Jacobian of each
  // horizon stage, the step of each parameter is rescaled so that the
  // perturbation changes the simulated traces (in weighted units) by
  // step_target relative to their size. Parameters differ by orders of
  // magnitude in their effect (a 1e-5 change of mu at mu = 1 moves a 2 s
  // trace as much as a 1e-3 change of b_m), so no single relative step
  // suits all: too small and the rtol-level integration noise of the
  // perturbed runs dominates the difference, too large and the flow is not
  // linear. Measured on 2 s traces at rtol 1e-10 (tests/identify): columns
  // reproducible to ~1e-3 need an output change of 3e-5..1e-4. Steps stay
  // within [1e-8, 1e-2] relative. 0 = always relative_step.
  double step_target{1e-4};
  // Ridders: central differences at ridders_initial_step / 2^k, k = 0 ..
  // ridders_levels - 1, extrapolated (Richardson, ratio 4); the entry with
  // the smallest error estimate is kept. 2 ridders_levels runs per parameter.
  double ridders_initial_step{1e-3};
  int ridders_levels{3};

  Loss loss{Loss::kNone};
  double loss_scale{2.0};  // in units of sigma: Huber/Cauchy threshold a

  // Growing horizon [s]: stages [0, horizon_start growth^k] up to the end of
  // the longest trace; a last stage shorter than 1.5x the previous one is
  // merged into the full trace. 0 = fit the whole trace at once.
  double horizon_start{0.1};
  double horizon_growth{2.0};

  // Channels with sigma 0 get a first estimate from the data
  // (EstimateNoiseSigma, floored at sigma_floor_fraction of the channel's
  // range); after the fit it is replaced by the RMS residual of the channel
  // (corrected for the P fitted degrees of freedom) and the last stage is
  // solved once more with the new weights.
  double sigma_floor_fraction{1e-9};

  // Multi-start: `starts` fits, the first from the initial guesses (if
  // include_initial_guess), the others from a seeded design over the bounds
  // box in z. An unbounded side of the box is replaced by initial / 4 (x 4)
  // in log space, initial -+ max(|initial|, 1) in linear space.
  int starts{1};
  // Screening of a multi-start single-shooting fit: with more starts than
  // this, every start is fitted through the growing-horizon stages up to
  // the first of at least a tenth of the record (and 0.4 s), and only this
  // many, those of lowest cost there, through the rest; the others are
  // reported as screened out (StartReport::screened_out). The short
  // horizons cost a small part of a whole fit, and a start whose cost
  // there is not among the lowest is in another basin. 0 = every start
  // through every stage.
  int screen_starts{2};
  StartDesign start_design{StartDesign::kHalton};
  std::uint64_t seed{1};
  bool include_initial_guess{true};

  // Ceres trust region, final stage and the re-weighted solve. The stages
  // before the last stop at fixed looser tolerances (function 1e-5,
  // gradient 1e-10, parameter 1e-7) whatever these are set to: they only
  // have to land in the next stage's basin. The simulator's tolerance is the
  // same in every stage.
  int max_iterations{100};
  double function_tolerance{1e-10};
  double gradient_tolerance{1e-14};
  double parameter_tolerance{1e-9};

  // Identifiability thresholds on J with unit-norm columns.
  // Singular values below this are a combination the data cannot determine
  // (to finite-difference accuracy; collinearity index above 1 / this).
  double rank_tolerance{1e-4};
  // A parameter whose standard error exceeds this fraction of its value (log
  // space: this SE in ln theta) is reported as poorly identified.
  double poor_relative_se{0.5};
  // A parameter whose SE from the samples of an earlier horizon stage
  // exceeds its final SE by more than this factor times sqrt(N / N_stage)
  // (what more data explains) is "poor": its SE describes one of many
  // equally good narrow minima of a chaotic fit, not the uncertainty (see
  // Fit()). Checked when the residual variance is > 0.1. Measured on 10 s,
  // 1 kHz noisy traces: the factor stays <= 3.1 at mu = 1.5 and 2.0 (regular
  // motion) and on a 2 s trace at mu = 1; it reaches 1e4 (mu), 100 (b_m) and
  // 4.8 (k_e) at mu = 1 over 10 s, where the estimates are 7900, 97 and 4.4
  // of their SEs from the truth.
  double stage_consistency{4.0};

  // Outliers (current spikes, a dropped encoder read): after the starts,
  // isolated samples (neither neighbour beyond it too) whose residual
  // exceeds k times the channel's robust noise level (1.4826 x the median
  // absolute weighted residual, at least the stated sigma) are dropped,
  // unless they are more than 0.5% of the channel (a misfit, left to the
  // adequacy tests), and the last stage is solved again; k is
  // chosen so that Gaussian noise puts a sample beyond it with probability
  // outlier_false_alarms / N per channel of N samples (0.01: k = 4.9 at
  // N = 5000). Repeated up to 3 times while new outliers appear. 0 =
  // never drop.
  double outlier_false_alarms{0.01};

  // Adequacy tests (FitReport::adequate): significance level of each test
  // (per channel; a false alarm on an adequate model about this often per
  // test), the Ljung–Box lags and the window around stick exits [s].
  double adequacy_alpha{1e-4};
  int ljung_box_lags{20};
  double stick_window{0.02};

  int threads{0};  // OpenMP threads for the perturbations; 0 = all

  // Called after every Ceres iteration of every solve, in the thread that
  // called Fit() (with run_starts: the thread that calls fit_one); empty =
  // no progress reports. Does not change the fit.
  std::function<void(const FitProgress&)> progress;

  // How a fit runs its starts (CompareModels() ignores it: its candidates
  // fit side by side). Called at most once per Fit(), for the first set of
  // starts; what follows (the screened starts' continuation, a refit by
  // multiple shooting of kAuto) runs on the calling thread. Empty (default):
  // one after another on the calling
  // thread, each on `threads` threads. Else Fit() calls it once, after
  // preparing the experiments, the start points and the start search, and
  // combines the outcomes exactly as the default does (the best is the ok
  // start of lowest cost, the lowest index among equal costs; the
  // simulations of every start are counted), so the report does not depend
  // on the order in which, or the process on which, each start was fitted.
  // Multiple shooting continues from the best start's windows: if fit_one
  // did not fit that start in this Fit() call, Fit() fits it once more
  // (the same start, so the same windows and numbers; its runs are not
  // counted again). A runner that returns an outcome whose report.index is
  // not its place fails the fit (ok == false, message naming the start).
  StartRunner run_starts;

  bool IsValid(std::string* error) const;
};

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

// Fits. Bad options or experiments give ok == false and a message naming the
// problem (never an exception); a start whose simulation fails is recorded
// in `starts` and skipped.
FitReport Fit(const std::vector<Experiment>& experiments, const FitOptions& options);

// The default parameter list: mu, b_m, k_e at the scenario's values.
std::vector<FitParameter> DefaultFitParameters();

// Simulates an experiment (its scenario, the raw recorded voltage if
// asked) at the trace times and applies its sensor model (the expected
// readings, SensorModel). False with a message on failure.
bool SimulateExperiment(const Experiment& experiment,
                        const SimulatorOptions& options, Trace* fitted,
                        std::string* error);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_FIT_H_
