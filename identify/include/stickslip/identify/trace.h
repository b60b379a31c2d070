// stickslip/identify/trace.h — a measured (or synthesised) trace in memory.
//
// Samples at times t_i [s] (strictly increasing, starting anywhere: a fit
// takes the first sample's time as the simulation's t = 0 unless the
// experiment says otherwise, Experiment::time_origin) of up to three channels:
//   current  c(t_i) [A]          armature current
//   angle    alpha(t_i) [rad]    unwrapped encoder angle, same origin as the
//                                model's alpha (alpha0 at t = 0)
//   voltage  v(t_i) [V]          source voltage, optional; when an experiment
//                                asks for it, it drives the simulation
//                                piecewise-linearly through the samples.
// An empty channel vector means "not recorded". Reading files is the CLI's
// business (cli/trace_csv.h); this struct is all the library sees.
#ifndef STICKSLIP_IDENTIFY_TRACE_H_
#define STICKSLIP_IDENTIFY_TRACE_H_

#include <string>
#include <vector>

namespace stickslip::identify {

// The voltage is a channel of a fit only when a noisy recorded voltage is
// smoothed (experiment.h, VoltageInput): its column is then fitted too.
enum class Channel { kCurrent, kAngle, kVoltage };
const char* ChannelName(Channel c);  // "current", "angle", "voltage"

struct Trace {
  std::vector<double> t;        // [s]
  std::vector<double> current;  // [A], empty or t.size()
  std::vector<double> angle;    // [rad], empty or t.size()
  std::vector<double> voltage;  // [V], empty or t.size()

  bool has_current() const { return !current.empty(); }
  bool has_angle() const { return !angle.empty(); }
  bool has_voltage() const { return !voltage.empty(); }
  size_t size() const { return t.size(); }
  bool Has(Channel c) const { return !Of(c).empty(); }
  const std::vector<double>& Of(Channel c) const {
    return c == Channel::kCurrent ? current : c == Channel::kAngle ? angle : voltage;
  }

  // Finite values, t strictly increasing, channel sizes equal to
  // t.size(), at least one of current/angle. Else "what: value" in *error.
  bool IsValid(std::string* error) const;
};

// Noise level of a channel estimated from the data alone, from second
// differences: for white noise e_i of standard deviation s on a signal that
// is smooth at the sampling scale, y_{i+1} - 2 y_i + y_{i-1} has variance
// 6 s^2. The estimate is robust (median of |second difference|, scaled for a
// Gaussian: s = median / (0.6745 sqrt 6)), so the few samples near a stick
// transition, where the signal is not smooth, do not inflate it. Returns 0
// for fewer than 3 samples or a channel that is not recorded.
double EstimateNoiseSigma(const std::vector<double>& y);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_TRACE_H_
