// stickslip/identify/synthesize.h — making a trace the way the lab rig would
// record it: simulate, sample, add noise, and read the result through the
// sensors of the fit's measurement model (sensors.h, SensorModel: the same
// gain, offsets, delay and encoder, with the same defaults).
//
//   s_i       = record_start + i / sample_rate, i = 0 .. floor((t_a -
//               record_start) sample_rate)                      [s, rig time]
//   t_i       = time_origin + i / sample_rate                   [s, the column]
//   current_i = current_gain c(s_i - delay) + current_offset + sigma_current z_i
//               (+ a spike with probability spike_rate)         [A]
//   angle_i   = Q(alpha(s_i - delay) + angle_offset + sigma_angle z'_i),
//               Q = q floor(x / q) (the default) or q round(x / q),
//               q = 2 pi / counts_per_rev (none when counts = 0) [rad]
//   voltage_i = v(s_i) + sigma_voltage z''_i                    [V]
// with z, z', z'' independent N(0, 1) from NormalGenerator(seed), drawn per
// sample in the order current, angle, voltage, then the spike's three
// uniforms (occurs, size in [spike_min, spike_max], sign); a channel with
// sigma = 0 or no spikes draws nothing. Before the start (s_i - delay < 0)
// the sensors show the initial state. Floor is a counter (error in [-q, 0],
// what the fit assumes unless told otherwise); round is an encoder read out
// at its nearest edge (error uniform in [-q/2, q/2], sd q / sqrt 12).
#ifndef STICKSLIP_IDENTIFY_SYNTHESIZE_H_
#define STICKSLIP_IDENTIFY_SYNTHESIZE_H_

#include <cstdint>
#include <string>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {

struct SynthesisOptions {
  double sample_rate{1000.0};   // samples per second [Hz], > 0
  double sigma_current{0.0};    // Gaussian noise sd on current [A], >= 0
  double sigma_angle{0.0};      // Gaussian noise sd on angle [rad], >= 0
  // The rig's sensors as the fit models them (sensors.h); here delay >= 0 (the
  // sensed channels behind the voltage [s]).
  SensorModel sensors;
  double record_start{0.0};     // rig time of the first sample [s], in [0, t_a)
  double time_origin{0.0};      // time column of the first sample [s]
  double sigma_voltage{0.0};    // Gaussian noise sd on the voltage column [V], >= 0
  double spike_rate{0.0};       // probability of a current spike per sample, [0, 1]
  double spike_min{0.5}, spike_max{2.0};  // spike sizes [A], 0 <= min <= max
  std::uint64_t seed{1};        // NormalGenerator seed
  bool current{true};           // record the current channel
  bool angle{true};             // record the angle channel
  bool voltage{false};          // record the voltage channel

  bool IsValid(std::string* error) const;
};

struct SynthesisResult {
  bool ok{false};
  std::string message{"not run"};
  Trace trace;
  SimulationResult simulation;  // the noise-free run (trajectory at t_i)
};

// Simulates `scenario` over [0, t_a] with `options`, sampled at
// i / sample_rate, and records the trace. Never throws for bad input: ok == false.
SynthesisResult Synthesize(const Scenario& scenario,
                           const SimulatorOptions& options,
                           const SynthesisOptions& synthesis);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_SYNTHESIZE_H_
