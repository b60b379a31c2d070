// identify/src/shooting_windows.h — the windows of a multiple-shooting fit
// (shooting.h): where they start, whether they start in
// stick, and their initial states from the data.
//
// Stick in the data. A sample is "stuck" when it lies in a run of at least
// StuckOptions::min_samples consecutive samples whose angle range is within
// StuckOptions::range: during stick the angle is frozen, so the range is the
// noise's (Gaussian: a run of 10-20 samples of sd s spans < 6 s with
// probability > 99.9%) or zero (an encoder, exact data). A slow slip of
// |omega| < range / run duration is classified stuck too; the windows start
// inside a run, at least `margin` samples from its ends, where that cannot
// happen.
#ifndef STICKSLIP_IDENTIFY_SRC_SHOOTING_WINDOWS_H_
#define STICKSLIP_IDENTIFY_SRC_SHOOTING_WINDOWS_H_

#include <vector>

#include "stickslip/identify/trace.h"
#include "stickslip/voltage.h"

namespace stickslip::identify::internal {

struct StuckOptions {
  int min_samples{10};  // shortest run counted as stick, >= 2
  double range{0.0};    // largest angle range of a stuck run [rad]
};

// Per sample: 1 if stuck (see above). Empty if the trace has no angle.
std::vector<char> StuckSamples(const Trace& trace, const StuckOptions& options);

// The angle noise sd a stuck run is judged by: the data's own, from second
// differences (not the channel's weight, which may be a scale for exact
// data: exact data stick exactly, an encoder to the count), but at most
// `channel_sigma` when that is > 0: where the sampling is coarse the second
// differences are the motion's, and a fast slip would read as stick.
double StuckNoiseSigma(const std::vector<double>& angle, double channel_sigma);

// The angle range a stuck run of Gaussian angle noise sd `sigma_angle`
// stays within: 6 sigma, plus rounding (1e-12 (1 + |angle|)).
double StuckRange(double sigma_angle, double angle_scale);

// One window of one experiment, in samples of its trace: it holds the
// residuals of samples [first, end) and runs from t[first] to t[end] (the
// next window's first sample; for the last window of the trace, end = size
// and the run stops at the last sample).
struct WindowPlan {
  int first{0};
  int end{0};
  bool stick{false};  // starts in stick: omega0 = 0, not a fitted coordinate
  // Initial state from the data (or from `fallback` where a channel is not
  // recorded): angle [rad], speed [rad/s], current [A]; the fit's
  // coordinates are offsets from it. A fit that re-plans its windows may
  // replace it by its trajectory's state; data_* keep the data's.
  double alpha{0.0}, omega{0.0}, c{0.0};
  double alpha_data{0.0}, omega_data{0.0}, c_data{0.0};
};

// The fallback state where a channel is missing: the simulation at the
// start point, at the trace times (empty vectors = none; then 0).
struct FallbackStates {
  std::vector<double> alpha, omega, c;
};

struct WindowPlanOptions {
  double window{0.5};        // nominal length [s], > 0
  // Nominal boundary times [s] (increasing, inside the trace); empty =
  // every `window` (the trace cut into round(duration / window) equal parts).
  std::vector<double> boundaries;
  // A boundary moves by up to this fraction of the gap to its nearer
  // nominal neighbour to the inside of a stuck run of the data (preferred:
  // the state there is the frozen angle and the relaxed current), else to
  // the fastest slip nearby.
  double boundary_search{0.25};
  int margin{5};             // samples between a boundary and a run's end
  int min_samples{20};       // fewest samples of a window
  StuckOptions stuck;
};

// The nominal boundaries of windows of length `window` over the trace.
std::vector<double> NominalBoundaries(const Trace& trace, double window);

// Windows covering the whole trace, in order; the first starts at sample 0.
std::vector<WindowPlan> PlanWindows(const Trace& trace, const WindowPlanOptions& options,
                                    const FallbackStates& fallback);

// The state of the data at sample i: stuck (the mean angle of the stuck run
// through i, omega 0) or not (a local quadratic fit of the angle over +-10
// samples: its value and slope); the current from a local quadratic fit
// over +-3 samples.
void DataState(const Trace& trace, const std::vector<char>& stuck, int i,
               const FallbackStates& fallback, WindowPlan* w);

// v(t + t0) as a profile of t: a sine becomes a Fourier series with the
// phase, a Fourier series gets its coefficients rotated, a piecewise-linear
// table is shifted (a non-periodic one cut to its knots around [t0, t1]).
VoltageProfile ShiftedVoltage(const VoltageProfile& v, double t0, double t1);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_SHOOTING_WINDOWS_H_
