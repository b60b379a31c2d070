// stickslip/uq/random_field.h — a random friction field (stickslip/friction.h)
// per ensemble sample: breakpoints a Poisson process along the rail, segment
// coefficients drawn independently from given distributions.
//
// The field of sample k is a pure function of (seed, k) through the sample's
// counter streams (random_stream.h), like its scalar inputs, so it is the same
// for any thread or process count and in any order:
//   breakpoints: x_1 = from + e_1, x_{i+1} = x_i + e_{i+1} while x < to, with
//     gaps e_i = -ln(u_i) / rate (exponential, mean 1 / rate), u_i the i-th
//     uniform of stream (seed, k, kFieldBreakpointStream): a homogeneous
//     Poisson process of `rate` on (from, to), so the number of breakpoints
//     is Poisson with mean rate (to - from) and, given their number, they are
//     independent and uniform on (from, to).
//   values: segment j (0-based, from the lower end of the rail) has
//     mu_j = mu.Quantile(u_{2j}) and mu_static_j = mu_static.Quantile(u_{2j+1})
//     (if mu_static is given; else mu_static_j = mu_j), u_i the i-th uniform
//     of stream (seed, k, kFieldValueStream). The first segments' values do
//     not depend on how many breakpoints follow.
// mu and mu_static are independent: a draw may have mu_static_j < mu_j
// (libsim allows it; docs/model.md). Under qmc the field still comes from
// the counter streams (its dimension is random); each replicate's
// scalar inputs stay quasi-random.
#ifndef STICKSLIP_UQ_RANDOM_FIELD_H_
#define STICKSLIP_UQ_RANDOM_FIELD_H_

#include <cstdint>
#include <limits>
#include <string>

#include "stickslip/friction.h"
#include "stickslip/uq/distribution.h"

namespace stickslip::uq {

// Stream ids of a sample's counter streams used by its random field.
constexpr std::uint64_t kFieldBreakpointStream = 2;
constexpr std::uint64_t kFieldValueStream = 3;

// The largest expected number of breakpoints, rate (to - from), accepted:
// beyond it a field is not a rail's friction but noise at the step size.
constexpr double kMaxExpectedBreakpoints = 10000.0;

struct RandomFrictionField {
  bool active{false};  // false: no random field (the base scenario's friction)
  double rate{0.0};    // breakpoints per metre of rail [1/m], >= 0; 0: one segment
  // The span (from, to) of the breakpoints [m], inside [-d, d]; NaN: -d and d
  // of the sample's scenario (the whole rail).
  double from{std::numeric_limits<double>::quiet_NaN()};
  double to{std::numeric_limits<double>::quiet_NaN()};
  Distribution mu;             // each segment's kinetic coefficient (draws >= 0)
  bool has_mu_static{false};   // false: each segment's mu_static = its mu
  Distribution mu_static;      // each segment's static coefficient (draws >= 0)

  // rate finite and >= 0, rate (to - from) <= kMaxExpectedBreakpoints;
  // from < to, both inside [-d_min, d_min] (d_min: the smallest d of any
  // sample); distributions valid, their extreme draws finite and >= 0. Else
  // writes "<key> = <value>: <reason>" (key rate, x_range, mu, mu_static)
  // to *error.
  bool IsValid(double d_min, std::string* error) const;
  // The field of sample `index` for eccentricity d [m] (active() fields
  // only). A breakpoint that rounds onto the previous one or onto an end
  // of the span is dropped (probability ~1e-16 per breakpoint).
  FrictionField Draw(std::uint64_t seed, std::uint64_t index, double d) const;
};

// The length-weighted mean of the kinetic coefficient over the rail [-d, d].
double MeanKinetic(const FrictionField& field, double d);

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_RANDOM_FIELD_H_
