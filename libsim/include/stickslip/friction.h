// stickslip/friction.h — cart-rail friction beyond one Coulomb coefficient:
// a friction field (coefficients as piecewise-constant functions of the cart
// position x = d cos(alpha)) and Stribeck's speed-dependent kinetic
// coefficient. The model with both is stated in docs/model.md (section 3,
// "Friction laws"); ModelParameters (model.h) holds their parameters.
#ifndef STICKSLIP_FRICTION_H_
#define STICKSLIP_FRICTION_H_

#include <cmath>
#include <string>
#include <vector>

namespace stickslip {

// Friction coefficients as piecewise-constant functions of the cart position
// x [m] on [-d, d]. Segment k (0..n) is the interval between breakpoints x_k
// and x_{k+1}, with x_0 = -d and x_{n+1} = d.
//
// Part of ModelParameters (friction_field): it is a property of the rail,
// like mu, and every job copies it with the scenario. While a field is set
// (active()) it replaces the scalar coefficients ModelParameters::mu and
// mu_static, which are then unused and not accessible by name: the named
// scalars of the field are "mu_1" .. "mu_{n+1}" and "mu_static_1" ..
// "mu_static_{n+1}" (1-based segment numbers, as a1..aK of a Fourier
// voltage), accepted by GetModelParameter / SetModelParameter and
// Scenario::Get / Set, so sweeps and fits can vary one segment's value.
//
// In slip the segment changes where the cart crosses a breakpoint (an exact
// event of the simulator, docs/model.md section 4); in stick the holding
// capacity is that of the stick position x*, and at a breakpoint exactly the
// larger of the two sides' (HoldingCapacity in model.h).
struct FrictionField {
  // Breakpoints x_1 < ... < x_n [m], strictly increasing, each inside
  // (-d, d). May be empty (one segment: a constant coefficient).
  std::vector<double> x;
  // Kinetic coefficient of each segment, n + 1 values, each >= 0. Empty:
  // no field (the scalar mu and mu_static apply).
  std::vector<double> mu;
  // Static coefficient of each segment, n + 1 values, each >= 0; empty:
  // the same as mu, segment by segment.
  std::vector<double> mu_static;

  bool active() const { return !mu.empty(); }
  int segments() const { return static_cast<int>(mu.size()); }
  double Kinetic(int k) const { return mu[static_cast<size_t>(k)]; }
  double Static(int k) const {
    return mu_static.empty() ? mu[static_cast<size_t>(k)] : mu_static[static_cast<size_t>(k)];
  }
  // The segment of cart position x_cart [m]: the number of breakpoints
  // below it. Exactly on a breakpoint, the side `heading` points to (> 0:
  // the segment above, else the one below).
  int Segment(double x_cart, double heading) const;
  // True if active() implies: n + 1 kinetic values (and n + 1 static ones
  // if given), all finite and >= 0, breakpoints finite, strictly increasing
  // and inside (-d, d) (d = the eccentricity [m]). Else writes
  // "friction_field.<member>[i] = value: reason" to *error.
  bool IsValid(double d, std::string* error) const;
};

// Stribeck's factor exp(-|u|^delta) of the speed ratio u = |v| / v_stribeck
// for an exponent delta > 0 (u may be passed signed: |u| is taken). The
// kinetic coefficient is mu + (mu_s - mu) StribeckFactor(u, delta): mu_s at
// rest, mu at speeds well above v_stribeck. delta = 2 and 1 are computed
// without pow (the smooth default, and the exponential law). Beyond
// |u|^delta = kStribeckCutoff the factor is 0: the term dropped,
// (mu_s - mu) exp(-40) = 4.2e-18 (mu_s - mu), is below half an ulp of mu_k
// whenever mu_s < 27 mu, and most slip is there, so no exp is taken.
constexpr double kStribeckCutoff = 40.0;
inline double StribeckFactor(double u, double delta) {
  const double a = std::fabs(u);
  const double p = delta == 2.0 ? a * a : (delta == 1.0 ? a : std::pow(a, delta));
  return p > kStribeckCutoff ? 0.0 : std::exp(-p);
}

}  // namespace stickslip

#endif  // STICKSLIP_FRICTION_H_
