// identify/src/fit_stages.h — the named stages of Fit() (fit.cc runs them in
// this order; fit.h states the method):
//   1. PrepareExperiments  experiments -> what the problem sees: recorded
//                          voltage, fitted channels, noise levels
//   2. ResolveSlots        fitted parameters -> coordinates z (space, scale,
//                          bounds), one copy per experiment for
//                          initial-state and voltage names
//   3. PlanHorizons        the growing-horizon stages
//   4. StartPoints         the initial guess and the seeded design in z
//   5. RunStart            one start through every horizon stage (Ceres)
//   6. Reweight            estimated noise levels -> RMS residuals, solve again
//   7. uncertainty.h       standard errors, identifiability, stage consistency
#ifndef STICKSLIP_IDENTIFY_SRC_FIT_STAGES_H_
#define STICKSLIP_IDENTIFY_SRC_FIT_STAGES_H_

#include <functional>
#include <string>
#include <vector>

#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/fit_report.h"
#include "stickslip/identify/method_choice.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/sensors.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

// Stage 1. Fills data (one per experiment; trace pointers into
// `experiments`, which must outlive them) and appends a ChannelFit per
// fitted channel, with its given or first-estimated sigma. False with
// *error naming the experiment (when there are several) and the problem.
bool PrepareExperiments(const std::vector<Experiment>& experiments, const FitOptions& options,
                        std::vector<ExperimentData>* data, std::vector<ChannelFit>* channels,
                        std::string* error);

// Stage 1b. options.parameters (or DefaultFitParameters()) plus, per
// experiment, the nuisance parameters of FitOptions::sensor_parameters and
// the initial state of an experiment whose start is estimated, each with
// its guess, scale and bounds (see fit_parameter.h). Names already listed, or in
// options.fixed, are not added.
std::vector<FitParameter> WithNuisance(const FitOptions& options,
                                       const std::vector<ExperimentData>& data);

// Residual weights of an encoder's angle channel: 1/sqrt(n) on each of a
// run of n identical readings (ExperimentData::weight).
std::vector<double> EncoderRunWeights(const std::vector<double>& angle);

// The initial state the first samples show: a cubic through the first
// 20 ms of angle (speed and angle at the first sample; see StartState),
// the mean of the first three currents. `trace` times are relative to the
// origin; sigma_angle is the angle's noise before the encoder.
StartGuess GuessStart(const Trace& trace, const Scenario& scenario, const SensorModel& sensors,
                      double sigma_angle);

// The recorded voltage column of `tr` (times from the origin) as the
// simulation's input (experiment.h, VoltageInput; voltage_fit.cc states the
// method). *profile holds the raw piecewise-linear column on entry and is
// replaced by the smooth profile when that is chosen. False with *error.
bool RecordedVoltageProfile(const Experiment& x, const Trace& tr, VoltageProfile* profile,
                            VoltageFitInfo* info, std::string* error);

// Stage 2. Slots of options.parameters (not empty) over the prepared
// experiments. False with *error naming the parameter.
bool ResolveSlots(const FitOptions& options, const std::vector<ExperimentData>& data,
                  std::vector<Slot>* slots, std::string* error);

// Stage 3. Horizons [s] of the stages, the last one the whole trace; a
// stage with no more residuals than parameters is dropped. Leaves the
// problem's horizon at the first stage.
std::vector<double> PlanHorizons(TraceProblem* problem, const FitOptions& options);

// Stage 4. options.starts points in z: the initial guesses first if
// options.include_initial_guess, then the start design over the box.
std::vector<std::vector<double>> StartPoints(const std::vector<Slot>& slots,
                                             const FitOptions& options);

// The predictability of the records at z (MethodChoice, method_choice.h): the
// growth Lambda = lambda T of a perturbation over each experiment's record
// along its simulation at z, lambda the finite-time Lyapunov exponent from
// the run's start (EstimateLyapunov, no transient); the largest in
// *choice, marked as checked `at` an estimate fitted to `horizon` seconds.
// Its runs are added to *simulations.
void RecordGrowth(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                  const std::vector<double>& z, const SimulatorOptions& simulator,
                  const char* at, double horizon, MethodChoice* choice, long* simulations);

// Stage 5. Start `index` from *z through every horizon; *z ends at its
// estimate. Records iterations, simulations, costs and wall time per stage.
// With options.method kAuto the start stops after a stage of at least
// 0.25 s whose estimate puts the record beyond options.max_growth
// (StartReport::unpredictable).
// With end_stage < horizons.size() only stages [0, end_stage) are run
// (the screening of FitOptions::screen_starts); ContinueStart runs the rest.
StartReport RunStart(TraceProblem* problem, int index, const std::vector<double>& horizons,
                     const FitOptions& options, std::vector<double>* z,
                     size_t end_stage = static_cast<size_t>(-1));
// Stages [report->stages.size(), end_stage) of a start begun by RunStart
// (its *z), appended to *report (cost, estimate, counters and time added).
void ContinueStart(TraceProblem* problem, const std::vector<double>& horizons,
                   const FitOptions& options, std::vector<double>* z, StartReport* report,
                   size_t end_stage = static_cast<size_t>(-1));

// Stage 5 over every start (single and multiple shooting): outcome i =
// fit_one(i) at (*outcomes)[i], computed one after another here or by
// options.run_starts (fit_options.h); every outcome's z has z_size entries. False
// with *error if the runner stopped or returned an outcome out of place.
bool StartOutcomes(const FitOptions& options, int n, size_t z_size, const StartFitter& fit_one,
                   std::vector<StartOutcome>* outcomes, std::string* error);

// The isolated samples of one channel's weighted residuals r[0..n) beyond
// the Gaussian tail of its robust noise level (FitOptions::
// outlier_false_alarms states the rule; weight(i) the sample's residual
// weight, 0 = already dropped); none when they are more than 0.5% of the
// channel (a misfit, not spikes).
std::vector<int> OutlierSamples(const double* r, int n, const std::function<double(int)>& weight,
                                double false_alarms);
// "outliers dropped (...): 9 current, 2 angle samples", or "" if none.
std::string OutlierNote(const std::vector<ChannelFit>& channels);

// Stage 6, at the full horizon and the best start's *z (updated): if some
// channel's sigma was estimated, the estimates are replaced by the RMS
// residuals (corrected for the fitted degrees of freedom) and, if the
// relative weights moved by more than 1.5x, the last stage is solved again.
// Updates report->channels, iterations and termination. False with *error
// if a simulation or the solve failed.
bool Reweight(TraceProblem* problem, const FitOptions& options, std::vector<double>* z,
              FitReport* report, std::string* error);

// Profile likelihood (profile_path.h), at the full horizon: re-solves from
// *z (updated) with slot `fixed` held; *objective is Ceres' final cost.
bool SolveHeld(TraceProblem* problem, std::vector<double>* z, const FitOptions& options,
               int fixed, double* objective, int* iterations, std::string* error);
// Ceres' objective at z: 1/2 sum of the robustified squared residuals.
bool TraceObjective(TraceProblem* problem, const std::vector<double>& z,
                    const FitOptions& options, double* objective, std::string* error);

// Ceres helpers shared by the single- and multiple-shooting solves.
// Box bounds of the slots on the parameter block z (the first slots.size()
// entries): all finite ones, or (later stages) only those within 0.25 of z.
void SetSlotBounds(const std::vector<Slot>& slots, bool all_bounds, double* z,
                   ceres::Problem* cp);
// Levenberg-Marquardt in z without Jacobi scaling, options' iteration limit,
// the final or (earlier stages) the looser tolerances; the linear solver is
// the caller's.
void ConfigureSolver(const FitOptions& options, bool final_stage, ceres::Solver::Options* so);
// ceres::Solve with Ceres' log quiet and options.progress called after every
// iteration (as `where`).
void RunCeresSolve(const FitOptions& options, const FitProgress& where,
                   ceres::Solver::Options* so, ceres::Problem* problem,
                   ceres::Solver::Summary* summary);

// Stage 5b, at the full horizon and the best start's *z (updated): drops
// the outliers of every channel (FitOptions::outlier_false_alarms) and
// solves the last stage again while new ones appear (at most 3 times).
// Counts them in report->channels and adds a note. False with *error if
// a simulation or the solve failed.
bool DropOutliers(TraceProblem* problem, const FitOptions& options, std::vector<double>* z,
                  FitReport* report, std::string* error);

// RMS residual [A] or [rad] of channel c (0 current, 1 angle) of
// experiment e, from the weighted residuals r at the problem's horizon; a
// run of n identical encoder readings counts as one sample
// (sqrt(sum r^2 / sum w^2) sigma).
double ChannelRms(const TraceProblem& problem, const std::vector<double>& r, int e, int c);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_FIT_STAGES_H_
