// stickslip/optimize/budget.h — what a real supply can give, measured on the
// actual v(t) over the horizon [0, t_a].
//
//   peak  = max_{t in [0, t_a]} |v(t)|                       [V]
//   rms   = sqrt( (1 / t_a) int_0^t_a v(t)^2 dt )            [V]
//   power = (1 / t_a) int_0^t_a v(t) c(t) dt                 [W]
// peak and rms depend on v alone; power needs the simulated current (the
// energy ledger's "input", libsim EnergyLedger::input).
//
// Measurement: piecewise-linear profiles exactly (the peak is at a knot or
// an end, the integral of a squared linear segment is closed form). Smooth
// profiles (sine, fourier): rms by 5-point Gauss-Legendre on panels of at
// most 1/16 of the period of the highest harmonic (relative error < 1e-12);
// peak by sampling 64 points per period of the highest harmonic and refining
// every local maximum of |v| by golden-section search to 1e-13 s, so the
// peak is exact to rounding, not to the grid.
#ifndef STICKSLIP_OPTIMIZE_BUDGET_H_
#define STICKSLIP_OPTIMIZE_BUDGET_H_

#include <limits>
#include <string>

#include "stickslip/voltage.h"

namespace stickslip::optimize {

// Every limit is optional: +inf = no limit. At least one must be finite for a
// design (without a budget the answer is "full voltage all the time").
struct SupplyBudget {
  double v_peak{std::numeric_limits<double>::infinity()};  // [V], > 0
  double v_rms{std::numeric_limits<double>::infinity()};   // [V], > 0
  double p_mean{std::numeric_limits<double>::infinity()};  // [W], > 0

  bool HasAny() const;
  bool IsValid(std::string* error) const;
};

struct VoltageMeasures {
  double peak{0.0};  // [V]
  double rms{0.0};   // [V]
};
VoltageMeasures MeasureVoltage(const VoltageProfile& v, double t_a);

// The constraint values of one profile, and whether they meet a budget.
struct ConstraintValues {
  double peak{0.0};   // [V]
  double rms{0.0};    // [V]
  double power{std::numeric_limits<double>::quiet_NaN()};  // [W]; NaN = not measured
  bool feasible{false};
  // Largest relative excess max(peak/v_peak, rms/v_rms, power/p_mean) - 1
  // (<= 0 when feasible).
  double violation{0.0};
};
// Fills `feasible` and `violation` of `c` for `budget`. A budget limit counts
// as met up to a relative 1e-12 (rounding of the measurement).
void CheckBudget(const SupplyBudget& budget, ConstraintValues* c);

}  // namespace stickslip::optimize

#endif  // STICKSLIP_OPTIMIZE_BUDGET_H_
