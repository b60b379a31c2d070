// stickslip/identify/experiment.h — one experiment of a fit: the fixed
// set-up (scenario, sensors, how the initial state and the voltage are
// taken) and the trace that was recorded.
//
// Contract: an Experiment is plain data that Fit() (fit.h) and the model
// comparison (compare.h) read and never change; SimulateExperiment gives
// the readings its set-up predicts at its trace times (the same simulation
// and sensor model the fit's residuals use).
#ifndef STICKSLIP_IDENTIFY_EXPERIMENT_H_
#define STICKSLIP_IDENTIFY_EXPERIMENT_H_

#include <limits>
#include <string>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {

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

// Simulates an experiment (its scenario, the raw recorded voltage if
// asked) at the trace times and applies its sensor model (the expected
// readings, SensorModel). False with a message on failure.
bool SimulateExperiment(const Experiment& experiment,
                        const SimulatorOptions& options, Trace* fitted,
                        std::string* error);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_EXPERIMENT_H_
