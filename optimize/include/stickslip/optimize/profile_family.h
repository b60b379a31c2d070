// stickslip/optimize/profile_family.h — voltage profiles as small parameter
// vectors with bounds, for design.
//
//   sine:             p = (v0, v1, omega_v)             v = v0 + v1 sin(omega_v t)
//   fourier:          p = (v0, omega_v, a1..aK, b1..bK)
//                     v = v0 + sum_k a_k cos(k omega_v t) + b_k sin(k omega_v t)
//   piecewise_linear: p = (period, knot0..knot{N-1})
//                     periodic table through (i period / N, knot_i), i = 0..N,
//                     knot_N = knot0 (so v is continuous and periodic)
// Units: voltages [V], omega_v [rad/s], period [s].
//
// Every family maps to a libsim VoltageProfile (sine -> kSine, fourier ->
// kFourier, piecewise_linear -> kPiecewiseLinear with periodic = true), so a
// designed profile is exactly what a simulate job accepts.
//
// A parameter with lower == upper is fixed (not searched). The voltage
// parameters (v0, v1, a_k, b_k, knots; not omega_v or period) are the ones
// v(t) is linear and homogeneous in: scaling them all by s scales v(t) by s,
// and so its peak and RMS. The budget projection (design.h) relies on that.
#ifndef STICKSLIP_OPTIMIZE_PROFILE_FAMILY_H_
#define STICKSLIP_OPTIMIZE_PROFILE_FAMILY_H_

#include <string>
#include <vector>

#include "stickslip/voltage.h"

namespace stickslip::optimize {

enum class FamilyKind { kSine, kFourier, kPiecewiseLinear };
const char* FamilyKindName(FamilyKind kind);  // "sine", "fourier", "piecewise_linear"
bool ParseFamilyKind(const std::string& name, FamilyKind* kind);

struct ProfileFamily {
  FamilyKind kind{FamilyKind::kSine};
  int harmonics{3};  // fourier: K >= 1
  int knots{8};      // piecewise_linear: N >= 2 knots per period
  // Bounds per parameter, in Names() order; sizes must equal size().
  std::vector<double> lower;
  std::vector<double> upper;

  // Default bounds for a supply of at most `v_max` volts: voltages in
  // [0, v_max] (fourier a_k, b_k in [-v_max/2, v_max/2]), omega_v in
  // [1, 100] rad/s, period in [2 pi / 100, 2 pi] s.
  static ProfileFamily Default(FamilyKind kind, double v_max, int size = 0);

  // Parameter names: "v0", "v1", "omega_v" | "v0", "omega_v", "a1".., "b1"..
  // | "period", "knot0", ...
  std::vector<std::string> Names() const;
  size_t size() const;
  // True for the parameters that v(t) is homogeneous in (see above).
  std::vector<bool> VoltageParameters() const;
  // The profile for parameters p (size() values).
  VoltageProfile ToProfile(const std::vector<double>& p) const;
  // Parameters of `v` in this family, if it has a representation (a sine in
  // the sine or fourier family; a fourier series with K harmonics). False
  // otherwise; bounds are not checked.
  bool ParametersOf(const VoltageProfile& v, std::vector<double>* p) const;
  // Index of `name` in Names(), or -1.
  int IndexOf(const std::string& name) const;
  // Sizes, finite bounds, lower <= upper, omega_v and period bounds > 0.
  // Messages name the parameter: "bounds of omega_v: lower 5 > upper 3".
  bool IsValid(std::string* error) const;
};

}  // namespace stickslip::optimize

#endif  // STICKSLIP_OPTIMIZE_PROFILE_FAMILY_H_
