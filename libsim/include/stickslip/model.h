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
//                            - sigma mu m g d |s|
//   mechanical in stick (paper Eqs. 11, 12): omega == 0, alpha frozen.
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
  Centripetal centripetal{Centripetal::kQuadratic};

  double EffectiveMuStatic() const {
    return mu_static.value_or(mu);
  }
  // Returns true if every parameter is finite and inside its bounds; else
  // writes "field = value: reason" to *error.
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

// Named access to the scalar model parameters (names as in the table above).
// Returns false for an unknown name.
bool GetModelParameter(const ModelParameters& p, const std::string& name,
                       double* value);
bool SetModelParameter(ModelParameters* p, const std::string& name,
                       double value);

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

// Torque that stick can hold at angle alpha. Normally mu_static governs; if
// a user sets mu_static < mu, a drive between the two capacities can neither
// stay stuck (static gives way) nor start to slip (kinetic friction exceeds
// the drive), so the Filippov sliding solution omega == 0 is taken: the
// holding capacity is max(mu_static, mu).
inline double HoldingCapacity(const ModelParameters& p, double alpha) {
  const double mu_hold = std::fmax(p.EffectiveMuStatic(), p.mu);
  return FrictionCapacity(p, mu_hold, alpha);
}

}  // namespace stickslip

#endif  // STICKSLIP_MODEL_H_
