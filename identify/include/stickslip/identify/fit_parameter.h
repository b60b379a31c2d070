// stickslip/identify/fit_parameter.h — one fitted scalar: its name, its
// experiment, its guess, bounds and the coordinate it is fitted in.
//
// Contract: a FitParameter names a Scenario::Set name (except t_a) or a
// sensor name (sensors.h); the fit maps it to a coordinate z of order 1
// (z = ln theta in log space, z = theta / scale in linear space; fit.h,
// "Fitted coordinates"). DefaultFitParameters() is the list a fit uses when
// FitOptions::parameters is empty.
#ifndef STICKSLIP_IDENTIFY_FIT_PARAMETER_H_
#define STICKSLIP_IDENTIFY_FIT_PARAMETER_H_

#include <limits>
#include <string>
#include <vector>

namespace stickslip::identify {

enum class Space { kAuto, kLinear, kLog };

// One fitted scalar: any name Scenario::Set accepts except t_a (model
// parameters, voltage scalars, alpha0, omega0, c0) or a sensor name
// (SensorParameterNames). Initial-state, voltage and sensor names are per
// experiment: each experiment gets its own copy, reported as "c0" with one
// experiment and "c0[k]" with several.
struct FitParameter {
  std::string name;
  // Per-experiment names: -1 = a copy for every experiment, k = experiment
  // k only. Model parameters: -1.
  int experiment{-1};
  // Linear space: the unit of z = x / scale; NaN = |initial| (1 if 0).
  double scale{std::numeric_limits<double>::quiet_NaN()};
  // Initial guess; NaN = the experiment's scenario value (for c0 without a
  // value: v(0)/r).
  double initial{std::numeric_limits<double>::quiet_NaN()};
  // Bounds; -inf/+inf = none. The parameter table's bounds (ModelParameterTable)
  // are always added (e.g. mu >= 0; in log space > 0).
  double lower{-std::numeric_limits<double>::infinity()};
  double upper{std::numeric_limits<double>::infinity()};
  // kAuto: log space for the model parameters that must be > 0 (l, r, k_e,
  // j_m, stribeck_exponent); scaled linear space z = x / |initial| for
  // everything else (b_m, mu, m, d, g, mu_static, c_v, v_stribeck and a
  // friction field's mu_K, mu_static_K may be 0; voltage and initial-state
  // names).
  Space space{Space::kAuto};
};

// The default parameter list: mu, b_m, k_e at the scenario's values.
std::vector<FitParameter> DefaultFitParameters();

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_FIT_PARAMETER_H_
