// stickslip/identify/sensors.h — the measurement model: the sensors between
// the rig's state and the recorded channels of one experiment.
//
// Contract: SensorModel maps the simulated current and angle to the
// expected readings (gain, offsets, delay, encoder quantiser); a fit
// (fit.h) and a synthesised record (synthesize.h) apply the same model with
// the same defaults. The four continuous numbers are fittable per
// experiment under the names SensorParameterNames() lists.
#ifndef STICKSLIP_IDENTIFY_SENSORS_H_
#define STICKSLIP_IDENTIFY_SENSORS_H_

#include <string>
#include <vector>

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

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_SENSORS_H_
