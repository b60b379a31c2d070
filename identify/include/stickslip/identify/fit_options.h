// stickslip/identify/fit_options.h — how a fit runs: the fitted parameters,
// the method, the finite differences, the growing horizon, multi-start,
// Ceres' tolerances, the identifiability, outlier and adequacy thresholds,
// progress reports and the runner of the starts.
//
// Contract: FitOptions is plain data; IsValid() says whether Fit() (fit.h)
// accepts it. Every field's default is the fit docs/identification.md
// describes; the options change how the fit searches and what it reports,
// never the model or the data.
#ifndef STICKSLIP_IDENTIFY_FIT_OPTIONS_H_
#define STICKSLIP_IDENTIFY_FIT_OPTIONS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/start_design.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/profile.h"
#include "stickslip/identify/shooting.h"
#include "stickslip/identify/start_search.h"

namespace stickslip::identify {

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
  // The default sits where single shooting's intervals stop covering the
  // truth (docs/identification.md, "Why max_growth = 6").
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
  // linear (the default's calibration: docs/identification.md, "Step
  // size"). Steps stay within [1e-8, 1e-2] relative. 0 = always
  // relative_step.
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
  int max_iterations{100};  // 1..100000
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
  // Fit()). Checked when the residual variance is > 0.1. The default
  // separates regular from chaotic records (docs/identification.md,
  // "Chaotic traces").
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
  int ljung_box_lags{20};  // 1..1000
  double stick_window{0.02};

  int threads{0};  // OpenMP threads for the perturbations, 0..4096; 0 = all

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

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_FIT_OPTIONS_H_
