// stickslip/model.h — parameters and vector field of the motor–scotch-yoke–cart
// system with Coulomb dry friction (the system of the paper "Nonlinear
// dynamics of a coupled system with dry-friction"; stated in docs/model.md).
//
// State (SI units): alpha [rad] motor angle, omega = d(alpha)/dt [rad/s],
// c [A] armature current. With s = sin(alpha), co = cos(alpha) and the
// configuration-dependent inertia J(alpha) = j_m + m d^2 s^2 [kg m^2]:
//
//   electrical, always (paper Eq. 9):
//       l dc/dt = v(t) - r c - k_e omega
//   mechanical in slip with direction sigma = +-1 (paper Eq. 10, corrected):
//       J(alpha) domega/dt = k_e c - b_m omega - m d^2 s co omega^2
//                            - sigma mu_k m g d |s| - c_v d^2 s^2 omega
//   mechanical in stick (paper Eqs. 11, 12): omega == 0, alpha frozen.
//
// mu_k is the kinetic coefficient: mu (the paper's model), or with Stribeck
// friction mu + (mu_s - mu) exp(-(|xdot| / v_stribeck)^delta) of the cart
// speed xdot = -d s omega, and with a friction field (friction.h) the
// segment's values at the cart position x = d co. c_v is a viscous cart
// friction (force -c_v xdot on the cart); it and Stribeck are off (0) by
// default, which is the paper's model.
//
// The paper prints the centripetal term as omega (b_m + m d^2 s co), i.e.
// linear in omega; that is a misprint (dimensionally inconsistent). The
// quadratic form is the default; the printed form stays selectable
// (Centripetal::kAsPrinted) so both can be compared.
#ifndef STICKSLIP_MODEL_H_
#define STICKSLIP_MODEL_H_

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "stickslip/friction.h"

namespace stickslip {

enum class Centripetal {
  kQuadratic,  // m d^2 s co omega^2: the physical model (default).
  kAsPrinted,  // m d^2 s co omega: the paper's Eq. (10) as printed.
};

// Model parameters in SI units; defaults are the paper's values (Table 1 and
// Section 3; g is not stated in the paper, 9.81 is assumed).
struct ModelParameters {
  double l{1.880e-4};    // armature inductance [H], > 0
  double r{0.307};       // armature resistance [Ohm], > 0
  double k_e{5.330e-2};  // EMF / torque constant [V/(rad/s) = N m/A], > 0
  double j_m{1.210e-4};  // motor + disk inertia [kg m^2], > 0
  double b_m{1.545e-4};  // viscous damping [N m/(rad/s)], >= 0
  double m{5.0};         // cart mass [kg], >= 0
  double d{0.01};        // pin eccentricity [m], >= 0
  double g{9.81};        // gravity [m/s^2], >= 0
  double mu{1.0};        // kinetic friction coefficient (acts in slip), >= 0
  // Static friction coefficient (holds stick), >= 0. Unset means "same as
  // mu", which is the paper's model.
  std::optional<double> mu_static;
  // Viscous cart friction [N s/m], >= 0: a force -c_v xdot on the cart, a
  // torque -c_v d^2 sin^2(alpha) omega on the motor in slip. 0 = none.
  double c_v{0.0};
  // Stribeck velocity [m/s], >= 0: > 0 makes the kinetic coefficient
  // mu + (mu_s - mu) exp(-(|xdot| / v_stribeck)^stribeck_exponent) of the
  // cart speed |xdot| (mu_s at rest, mu when fast); 0 = off (Coulomb mu).
  double v_stribeck{0.0};
  // Stribeck exponent delta [1], > 0 (used only with v_stribeck > 0).
  double stribeck_exponent{2.0};
  // Position-dependent mu and mu_s; inactive (empty) by default. When
  // active it replaces mu and mu_static (friction.h).
  FrictionField friction_field;
  Centripetal centripetal{Centripetal::kQuadratic};

  double EffectiveMuStatic() const {
    return mu_static.value_or(mu);
  }
  bool stribeck() const { return v_stribeck > 0.0; }
  // Returns true if every parameter is finite and inside its bounds and the
  // friction field is valid for d; else writes "field = value: reason" to
  // *error.
  bool IsValid(std::string* error) const;
};

// One row of the parameter table: name (the paper's symbol), unit, bounds.
// Used for validation, sweeps and the bounds of identify's fits.
struct ParameterInfo {
  const char* name;
  const char* unit;
  const char* description;
  double lower;         // inclusive lower bound unless strictly_positive
  bool strictly_positive;
};
const std::vector<ParameterInfo>& ModelParameterTable();

// The table's row for `name`, also for the scalars of a friction field
// ("mu_2" gets the row of "mu", "mu_static_2" that of "mu_static"); null
// for any other name.
const ParameterInfo* FindParameterInfo(const std::string& name);

// Named access to the scalar model parameters (names as in the table above,
// and with an active friction field "mu_k" / "mu_static_k" for its segments
// k = 1..n+1 instead of "mu" / "mu_static"). Returns false for a name the
// model does not have. Setting "mu_static_k" of a field without static
// values first copies the kinetic ones.
bool GetModelParameter(const ModelParameters& p, const std::string& name,
                       double* value);
bool SetModelParameter(ModelParameters* p, const std::string& name,
                       double value);
// The scalar names the model has: the table's, with an active friction
// field its segments' names in place of "mu" and "mu_static".
std::vector<std::string> ModelParameterNames(const ModelParameters& p);

// Configuration-dependent inertia J(alpha) = j_m + m d^2 sin^2(alpha).
inline double Inertia(const ModelParameters& p, double alpha) {
  const double s = std::sin(alpha);
  return p.j_m + p.m * p.d * p.d * s * s;
}

// Friction torque capacity mu m g d |sin(alpha)| [N m] for a coefficient mu.
inline double FrictionCapacity(const ModelParameters& p, double mu_coeff,
                               double alpha) {
  return mu_coeff * p.m * p.g * p.d * std::fabs(std::sin(alpha));
}

// The coefficient that holds stick, from the static coefficient mu_s and the
// kinetic one mu: normally mu_s; if mu_s < mu_k(0), the kinetic coefficient
// of a slip starting from rest, a drive between the two capacities can
// neither stay stuck (static gives way) nor start to slip (kinetic friction
// exceeds the drive), so the Filippov sliding solution omega == 0 is taken:
// max(mu_s, mu_k(0)). mu_k(0) is mu for Coulomb friction and mu_s with
// Stribeck friction (which then holds with mu_s whatever mu).
inline double HoldingCoefficient(const ModelParameters& p, double mu_s, double mu) {
  return std::fmax(mu_s, p.stribeck() ? mu_s : mu);
}

// Torque that stick can hold at angle alpha [N m]: the holding coefficient
// (above) times m g d |sin(alpha)|. With a friction field, of the segment of
// x = d cos(alpha); exactly on a breakpoint the larger of the two sides'
// (the rail there can hold what either side holds).
double FieldHoldingCapacity(const ModelParameters& p, double alpha);
inline double HoldingCapacity(const ModelParameters& p, double alpha) {
  if (p.friction_field.active()) return FieldHoldingCapacity(p, alpha);
  return FrictionCapacity(p, HoldingCoefficient(p, p.EffectiveMuStatic(), p.mu), alpha);
}

}  // namespace stickslip

#endif  // STICKSLIP_MODEL_H_
