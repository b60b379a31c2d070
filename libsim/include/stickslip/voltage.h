// stickslip/voltage.h — source voltage profiles v(t) [V], t in [s].
//
//   constant:          v(t) = v0
//   sine (paper Eq. 4): v(t) = v0 + v1 sin(omega_v t)
//   Fourier series:    v(t) = v0 + sum_k [a_k cos(k omega_v t) + b_k sin(k omega_v t)]
//   piecewise linear:  linear interpolation through (times[i], values[i]);
//                      held constant outside [times.front(), times.back()],
//                      or repeated with period times.back() - times.front()
//                      when periodic. Its kinks are reported by Kinks() so the
//                      integrator can stop at them instead of stepping over a
//                      discontinuous derivative.
//
// One plain struct with a kind tag rather than a class hierarchy: v(t) sits in
// the innermost loop of the simulator, and a switch on a tag is cheaper and
// easier to copy between threads than a virtual call behind a pointer.
#ifndef STICKSLIP_VOLTAGE_H_
#define STICKSLIP_VOLTAGE_H_

#include <string>
#include <vector>

namespace stickslip {

enum class VoltageKind { kConstant, kSine, kFourier, kPiecewiseLinear };

struct VoltageProfile {
  VoltageKind kind{VoltageKind::kSine};
  double v0{4.0};        // constant level / offset [V]
  double v1{4.0};        // sine amplitude [V] (kSine)
  double omega_v{30.0};  // sine / Fourier base angular frequency [rad/s]
  std::vector<double> a;  // Fourier cosine amplitudes a_1..a_K [V]
  std::vector<double> b;  // Fourier sine amplitudes b_1..b_K [V]
  std::vector<double> times;   // piecewise-linear knot times [s], increasing
  std::vector<double> values;  // piecewise-linear knot values [V]
  bool periodic{false};        // piecewise linear: repeat the table

  static VoltageProfile Constant(double v);
  static VoltageProfile Sine(double v0, double v1, double omega_v);
  static VoltageProfile Fourier(double v0, double omega_v,
                                std::vector<double> a, std::vector<double> b);
  static VoltageProfile PiecewiseLinear(std::vector<double> times,
                                        std::vector<double> values,
                                        bool periodic = false);

  // v(t) [V].
  double operator()(double t) const;
  // dv/dt [V/s] (one-sided from the right at kinks).
  double Derivative(double t) const;
  // Times in (t0, t1] where dv/dt is discontinuous, sorted.
  std::vector<double> Kinks(double t0, double t1) const;
  // Finite numbers, strictly increasing knot times, matching sizes, ...
  bool IsValid(std::string* error) const;
  // Human-readable kind name: "constant", "sine", "fourier", "piecewise_linear".
  const char* KindName() const;

  // Named scalar access for sweeps: "v0", "v1", "omega_v", and "a1".."aK",
  // "b1".."bK" for a Fourier series. False for a name this kind does not have.
  bool Get(const std::string& name, double* value) const;
  bool Set(const std::string& name, double value);
};

// The profile seen by a clock that starts at t0: w(t) = v(t + t0), exactly
// (a sine becomes the one-harmonic Fourier series v0 + v1 sin(omega_v t0)
// cos(omega_v t) + v1 cos(omega_v t0) sin(omega_v t); a Fourier series's
// harmonics are rotated by k omega_v t0; a table's knot times are moved by
// -t0). For a simulation that starts mid-record, or a delayed input (t0 =
// -delay). t0 = 0 returns v unchanged.
VoltageProfile TimeShifted(const VoltageProfile& v, double t0);

}  // namespace stickslip

#endif  // STICKSLIP_VOLTAGE_H_
