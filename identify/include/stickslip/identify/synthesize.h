// stickslip/identify/synthesize.h — making a trace the way the lab rig would
// record it: simulate, sample, add noise, quantise the encoder.
//
//   t_i       = i / sample_rate, i = 0 .. floor(t_a sample_rate)   [s]
//   current_i = c(t_i) + sigma_current z_i                          [A]
//   angle_i   = q round((alpha(t_i) + sigma_angle z'_i) / q),
//               q = 2 pi / counts_per_rev (no rounding when counts = 0) [rad]
//   voltage_i = v(t_i) (exact; the rig's voltage command)            [V]
// with z, z' independent N(0, 1) from NormalGenerator(seed), drawn in the
// order current_0, angle_0, current_1, angle_1, ... (a channel with sigma = 0
// draws nothing). Rounding to the nearest count is an ideal encoder read out
// at its nearest edge; its error is uniform in [-q/2, q/2] (sd q / sqrt 12).
#ifndef STICKSLIP_IDENTIFY_SYNTHESIZE_H_
#define STICKSLIP_IDENTIFY_SYNTHESIZE_H_

#include <cstdint>
#include <string>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {

struct SynthesisOptions {
  double sample_rate{1000.0};   // samples per second [Hz], > 0
  double sigma_current{0.0};    // Gaussian noise sd on current [A], >= 0
  double sigma_angle{0.0};      // Gaussian noise sd on angle [rad], >= 0
  long counts_per_rev{0};       // encoder counts per revolution; 0 = exact angle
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
