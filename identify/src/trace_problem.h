// identify/src/trace_problem.h — the least-squares problem behind Fit():
// fitted coordinates z -> scenarios -> simulations -> weighted residuals,
// and their finite-difference Jacobian, run in parallel.
//
// Residual layout: experiment by experiment; inside one, the current samples,
// the angle samples, then the voltage samples (only when a smoothed
// recorded voltage is fitted: r = (v_i - V(t_i)) / sigma_v), each restricted to t_i <= horizon (t relative to
// the experiment's time origin):
//   r_i = w_i (y_measured - y_predicted) / sigma_channel,
// y_predicted the sensor model (sensors.h, SensorModel) applied to the
// simulation: gain c + offset for the current, alpha + offset - q/2 (the
// mean floor reading; 0 for round) for the angle, both at t_i - delay; w_i
// = 1, or 1/sqrt(n) on each reading of a run of n identical encoder
// readings (see ExperimentData::weight).
#ifndef STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_
#define STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "sensor_readings.h"
#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/sensors.h"

namespace stickslip::identify::internal {

// One fitted coordinate.
struct Slot {
  std::string name;           // as reported: "mu", "c0[1]"
  std::string scenario_name;  // as Scenario::Set (or SensorModel::Set) takes it
  int experiment{-1};         // -1: shared by all experiments
  bool sensor{false};         // a SensorModel name, not a Scenario one
  bool log_space{false};
  // Linear space: z = x / scale, scale = |initial| (1 if the guess is 0), so
  // that every z is of order 1 whatever the unit (b_m ~ 1e-4, mu ~ 1).
  double scale{1.0};
  // The scale is the parameter's natural unit (FitParameter::scale given),
  // not its initial value: a parameter whose value may be 0 (an offset, a
  // delay) is "poor" when its SE exceeds max(|estimate|, scale) x
  // poor_relative_se.
  bool unit_scale{false};
  double lower{0.0}, upper{0.0};      // physical bounds (may be infinite)
  double z_lower{0.0}, z_upper{0.0};  // the same in z
  double initial{0.0};                // physical
  bool Affects(int e) const { return experiment < 0 || experiment == e; }
  double ToPhysical(double z) const;
  double ToInternal(double x) const;
};

// The finite differences of a fit's options, with the given step target.
estimation::DifferenceOptions Differences(const FitOptions& o, double step_target);

// `base` (experiment e's scenario) with the slots that affect e set from z
// (the model, voltage and initial-state slots; sensor slots are
// SlotSensors').
Scenario SlotScenario(const Scenario& base, int e, const std::vector<Slot>& slots,
                      const double* z);
// `base` (experiment e's sensors) with the sensor slots that affect e set.
SensorModel SlotSensors(const SensorModel& base, int e, const std::vector<Slot>& slots,
                        const double* z);

// What a record's first samples say about its initial state (GuessStart).
struct StartGuess {
  bool moving{false};     // the initial speed is significant
  bool displaced{false};  // at rest, but not at the stated alpha0
  double alpha0{0.0}, omega0{0.0}, c0{0.0};  // [rad], [rad/s], [A]
};

// How a recorded voltage column was turned into the simulation's input.
struct VoltageFitInfo {
  double sigma{0.0};      // the column's noise (second differences) [V]
  bool smoothed{false};   // replaced by a Fourier series
  int harmonics{0};
  double omega{0.0};      // its base frequency [rad/s]
  double rms{0.0};        // its RMS residual against the column [V]
  bool warn{false};       // `note` is a warning
  std::string note;       // "" = nothing to report
};

// One experiment as the problem sees it.
struct ExperimentData {
  Scenario scenario;     // voltage already replaced by a recorded one
  // The trace with times relative to the time origin (t = 0 is the
  // simulation's start).
  std::shared_ptr<const Trace> trace;
  double origin{0.0};    // trace time of t = 0 [s]
  SensorModel sensors;   // fixed values (fitted ones replaced per z)
  StartState start{StartState::kGiven};  // as resolved (never kAuto)
  StartGuess guess;      // from the first samples (the initial state if estimated)
  bool estimate_omega0{false};  // omega0 is fitted (moving start, or asked)
  VoltageFitInfo voltage_fit;
  // Channels by index: 0 current, 1 angle, 2 voltage (Channel's order).
  bool fit_channel[3]{false, false, false};
  double sigma[3]{1.0, 1.0, 1.0};  // [A], [rad], [V]
  int num_channels() const { return fit_channel[0] + fit_channel[1] + fit_channel[2]; }
  // Channels fitted before channel c (its block of rows in the residuals).
  int rank(int c) const {
    int k = 0;
    for (int i = 0; i < c; ++i) k += fit_channel[i];
    return k;
  }
  // Residual weights per sample of the channel; empty = 1 everywhere. The
  // angle of an encoder: 1/sqrt(n) on each of a run of n identical
  // readings. While the angle moves less than a count between samples (a
  // stick episode, slow slip) the quantisation error is one number for
  // the whole run, not n independent ones; so the run carries the weight
  // of one observation of variance sigma^2 + q^2/12.
  std::vector<double> weight[3];
  double Weight(int channel, int i) const {
    return weight[channel].empty() ? 1.0 : weight[channel][static_cast<size_t>(i)];
  }
};

// True if z puts a fitted mu_static below the kinetic coefficient mu of an
// experiment whose friction has no Stribeck law. The holding capacity is
// max(mu_s, mu) there, so every mu_s <= mu is the same model: a flat
// region where mu_static's column is zero, which a fit that steps into it
// does not leave. A fit rejects such a point as it rejects one outside the
// bounds. (With a Stribeck law mu_s < mu is a different model, friction
// rising with speed, and is not rejected.)
bool StaticBelowKinetic(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                        const double* z);

// The sensed channels of one run: the state at times[i] - delay (times
// relative to the origin; before 0 the initial state), through the sensor
// model: current = gain c + offset, angle = alpha + offset + bias (bias
// -q/2 for a floor encoder, else 0). samples[i] is the state used (mode
// included; t = times[i] - delay). False with *error if the run failed.
struct Sensed {
  std::vector<double> current, angle;
  std::vector<double> voltage;  // filled by the caller when fitted
  std::vector<Sample> samples;
};
//
// delay_voltage: the initial state is the one the first sample shows (an
// estimated start, mid-motion): the simulation starts at the first sensed
// instant, samples at times[i] and is driven by the voltage delayed by
// `delay` (DelayedVoltage), so that no sample falls before the start.
bool SimulateSensed(HybridSimulator& sim, const Scenario& scenario, const SensorModel& sensors,
                    const std::vector<double>& times, int n, const SimulatorOptions& options,
                    bool delay_voltage, Sensed* out, std::string* error);

// The columns of the residuals' Jacobian in the offsets and the current
// gain (slot s, a sensor slot other than the delay), from the residuals
// alone: r = w (y - gain c - offset) / sigma. Fills the rows of samples
// [first, first + count) of experiment x, channel by channel (its fitted
// ones, each `count` rows) from `base` (the residuals, same layout) into
// `column`. `m` the sensors at the point, dx_dz the slot's d(physical)/dz.
void SensorColumn(const Slot& s, const SensorModel& m, double dx_dz, const ExperimentData& x,
                  int first, int count, const double* base, double* column);

// v(t - tau) as a profile of the same kind (sine becomes Fourier): the
// Fourier coefficients rotated by k omega tau, piecewise-linear knots
// shifted (held before the first), a constant unchanged.
VoltageProfile DelayedVoltage(const VoltageProfile& v, double tau);

// The residual vector as a SampledFunction: one block per experiment, the
// finite-difference Jacobian from estimation::SampledJacobian (perturbed runs
// in parallel on one simulator per thread, steps calibrated per horizon).
class TraceProblem : public estimation::SampledFunction {
 public:
  TraceProblem(std::vector<ExperimentData> experiments, std::vector<Slot> slots,
               const FitOptions& options);
  ~TraceProblem() override;

  // Uses the samples with t_i <= horizon (every experiment) from now on.
  void SetHorizon(double horizon);
  double horizon() const { return horizon_; }
  int num_parameters() const { return static_cast<int>(slots_.size()); }
  int num_residuals() const { return total_; }
  // Offset and count of experiment e's residuals; samples of a channel.
  int offset(int e) const { return offset_[static_cast<size_t>(e)]; }
  // First residual of channel c (0 current, 1 angle, 2 voltage) of experiment e.
  int channel_offset(int e, int c) const {
    return offset(e) + samples(e) * experiments_[static_cast<size_t>(e)].rank(c);
  }
  int samples(int e) const { return samples_[static_cast<size_t>(e)]; }
  const std::vector<ExperimentData>& experiments() const { return experiments_; }
  const std::vector<Slot>& slots() const { return slots_; }
  // Sets the weight of sample i of a channel (0 drops it: an outlier).
  void set_weight(int e, int channel, int i, double w) {
    std::vector<double>& v = experiments_[static_cast<size_t>(e)].weight[channel];
    if (v.empty()) v.assign(experiments_[static_cast<size_t>(e)].trace->size(), 1.0);
    v[static_cast<size_t>(i)] = w;
    last_valid_ = false;
    jacobian_valid_ = false;
  }
  void set_sigma(int e, int channel, double sigma) {
    experiments_[static_cast<size_t>(e)].sigma[channel] = sigma;
    last_valid_ = false;
    jacobian_valid_ = false;
  }

  // The scenario of experiment e at z (t_a not set).
  Scenario ScenarioAt(int e, const double* z) const;
  // The sensor model of experiment e at z.
  SensorModel SensorsAt(int e, const double* z) const;

  // Weighted residuals at z (size num_residuals()). False with *error if a
  // simulation failed.
  bool Residuals(const double* z, double* r, std::string* error);
  // Residuals and the row-major N x P Jacobian dr/dz.
  bool ResidualsAndJacobian(const double* z, double* r, double* jacobian,
                            std::string* error);

  long simulations() const { return simulations_.load(); }
  const std::string& last_error() const { return last_error_; }

  // estimation::SampledFunction: experiment e is block e.
  int num_coordinates() const override { return num_parameters(); }
  int num_blocks() const override { return static_cast<int>(experiments_.size()); }
  int num_rows() const override { return total_; }
  int block_offset(int e) const override { return offset(e); }
  bool DependsOn(int e, int k) const override {
    return slots_[static_cast<size_t>(k)].Affects(e);
  }
  double lower(int k) const override { return slots_[static_cast<size_t>(k)].z_lower; }
  double upper(int k) const override { return slots_[static_cast<size_t>(k)].z_upper; }
  // 1 in log space (z = ln theta is relative already), max(|z|, 1) in
  // linear space (z = x / |initial|).
  double StepUnit(int k, const double* z) const override;
  // The simulated traces in weighted units: y / sigma - r.
  double SignalNorm2(const double* r) const override;
  // The offsets and the current gain act on the simulated channels only:
  // their columns follow from the residuals (r = w (y - gain c - offset) /
  // sigma), exactly, without perturbed runs.
  bool ColumnFromBase(int e, int k) const override;
  void BaseColumn(int e, int k, const double* z, const double* base,
                  double* column) const override;
  // Simulates experiment e at z (with z[k] += dz) into out: its residuals.
  bool EvaluateBlock(HybridSimulator& sim, int e, const double* z, int k, double dz,
                     std::vector<double>* out, std::string* error) const override;

 private:
  std::vector<ExperimentData> experiments_;
  std::vector<Slot> slots_;
  SimulatorOptions sim_options_;
  estimation::SimulatorPool pool_;
  estimation::SampledJacobian jacobian_;
  double horizon_{0.0};
  std::vector<int> samples_;  // per experiment: samples with t <= horizon
  std::vector<int> offset_;   // per experiment: first residual
  int total_{0};
  mutable std::atomic<long> simulations_{0};
  std::string last_error_;
  // Cache of the last unperturbed evaluation (Ceres evaluates the cost at a
  // trial point, then the Jacobian at the same point if the step is taken).
  bool last_valid_{false};
  bool jacobian_valid_{false};  // last_j_ belongs to last_z_
  std::vector<double> last_z_, last_r_, last_j_;
};

// The robust loss per residual: r~ = sgn(r) sqrt(rho(r^2)) in place, and
// factors[i] = dr~/dr (rho'(r^2) r / r~; 1 for r = 0), by which row i of a
// Jacobian is scaled. factors may be nullptr. Nothing when loss is nullptr.
void RobustifyResiduals(const ceres::LossFunction* loss, int n, double* residuals,
                        double* factors);

// The loss function of a FitOptions::loss (nullptr for kNone).
std::unique_ptr<ceres::LossFunction> MakeLoss(Loss loss, double loss_scale);

// The Ceres view of a TraceProblem: one residual block over all samples,
// one parameter block z. The robust loss is applied per residual here (a
// Ceres LossFunction would act on the whole block): r~ = sgn(r) sqrt(rho(r^2)),
// dr~/dz = rho'(r^2) r / r~ dr/dz, so that 1/2 sum r~^2 = 1/2 sum rho(r^2).
class TraceCostFunction : public ceres::CostFunction {
 public:
  TraceCostFunction(TraceProblem* problem, Loss loss, double loss_scale);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  void ApplyLoss(double* residuals, double* jacobian) const;
  TraceProblem* problem_;
  std::unique_ptr<ceres::LossFunction> loss_;
};

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_
