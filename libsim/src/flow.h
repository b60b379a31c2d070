// Internal: the model's vector field in each mode of the hybrid automaton
// (stickslip/model.h, docs/model.md), on plain arrays y = (alpha, omega, c)
// (state.h). With s = sin(alpha), co = cos(alpha), J = j_m + m d^2 s^2:
//
//   every mode:  l c' = v(t) - r c - k_e omega                (paper Eq. 9)
//   slip sigma:  alpha' = omega,
//                J omega' = k_e c - b_m omega - m d^2 s co omega^2
//                           - sigma mu_k m g d |s|            (Eq. 10 corrected)
//                           - c_v d^2 s^2 omega               (viscous cart)
//   stick:       alpha' = omega' = 0                          (Eqs. 11, 12)
//
// mu_k is the location's kinetic coefficient mu (per segment of a friction
// field), or with Stribeck friction
//   mu_k = mu + (mu_s - mu) exp(-(|xdot| / v_stribeck)^delta),
//   |xdot| = d |s| sigma omega (the cart's speed: sigma omega = |omega|),
// smooth inside a half turn and a slip direction. The paper's model (c_v = 0,
// no Stribeck) takes none of these extra terms: its field is evaluated by
// the same expressions, bit for bit, as without them.
//
// Half-turn split: a method that splits slip at dead centres
// (Capabilities::splits_half_turns) integrates each half turn with |s|
// written s_sign s, s_sign = the sign of sin(alpha) on that half turn: a
// smooth field, whose half turn the automaton's dead-centre witness ends.
//
// The flow knows nothing of integrators: no tolerances, no root slots.
#ifndef STICKSLIP_SRC_FLOW_H_
#define STICKSLIP_SRC_FLOW_H_

#include <cmath>

#include "fast_trig.h"
#include "state.h"
#include "stickslip/model.h"
#include "stickslip/trajectory.h"
#include "stickslip/voltage.h"

namespace stickslip {
namespace internal {

// sin and cos of a Runge-Kutta step's starting angle, from which the stages'
// angles (start + a small offset) get theirs by angle addition (RhsNear).
struct SinCosBase {
  double sin{0.0};
  double cos{1.0};
};

struct Flow {
  // Parameters of the run (Configure). md2 = m d^2, mgd = m g d,
  // cvd2 = c_v d^2 [N m s], stribeck_scale = d / v_stribeck [s].
  double l{}, r{}, k_e{}, j_m{}, b_m{}, md2{}, mgd{}, cvd2{};
  double stribeck_scale{0.0}, stribeck_exponent{2.0};
  double stribeck_cutoff{0.0};  // |u| beyond which the factor is 0: kStribeckCutoff^(1/delta)
  bool quadratic{true};          // centripetal term m d^2 s co omega^2 (else * omega)
  bool split_half_turns{false};  // |s| = s_sign s inside a half turn
  bool stribeck{false};          // v_stribeck > 0
  bool extra_terms{false};       // stribeck or c_v > 0: SlipRhs adds ExtraTorque
  // The location whose field Rhs evaluates (SetMode).
  Mode mode{Mode::kStick};
  double sigma{0.0};            // +1 / -1 in slip, 0 in stick
  double mu_k{0.0};             // kinetic coefficient mu of the location
  double friction_torque{0.0};  // sigma mu_k m g d in slip, 0 in stick [N m]
  double stribeck_torque{0.0};  // sigma (mu_s - mu_k) m g d with Stribeck, else 0 [N m]
  double s_sign{1.0};           // sign of sin(alpha) on the half turn (split only)

  // The field of parameters p under voltage *v (kept by pointer: it must
  // outlive the runs that evaluate this flow).
  void Configure(const ModelParameters& p, const VoltageProfile* v, bool split) {
    l = p.l;
    r = p.r;
    k_e = p.k_e;
    j_m = p.j_m;
    b_m = p.b_m;
    md2 = p.m * p.d * p.d;
    mgd = p.m * p.g * p.d;
    cvd2 = p.c_v * p.d * p.d;
    stribeck = p.stribeck();
    stribeck_scale = stribeck ? p.d / p.v_stribeck : 0.0;
    stribeck_exponent = p.stribeck_exponent;
    stribeck_cutoff = stribeck ? std::pow(kStribeckCutoff, 1.0 / p.stribeck_exponent) : 0.0;
    extra_terms = stribeck || cvd2 > 0.0;
    quadratic = p.centripetal == Centripetal::kQuadratic;
    split_half_turns = split;
    voltage_ = v;
    sine_ = v->kind == VoltageKind::kSine;
    v0_ = v->v0;
    v1_ = v->v1;
    omega_v_ = v->omega_v;
  }
  // Selects the field of `mode` (direction sigma = +-1 in slip) on the half
  // turn where sin(alpha) has the sign `half_turn`, with the coefficients
  // mu_kinetic, mu_static of the location (a friction field's segment; the
  // location carries them, Location::mu_kinetic, so the flow keeps no copy
  // of the model's mu). Every slip evaluation follows a SetMode.
  void SetMode(Mode m, double slip_sigma, double half_turn, double mu_kinetic,
               double mu_static) {
    mode = m;
    sigma = slip_sigma;
    mu_k = mu_kinetic;
    friction_torque = sigma * mu_k * mgd;
    stribeck_torque = stribeck ? sigma * (mu_static - mu_k) * mgd : 0.0;
    s_sign = half_turn;
  }

  // Stribeck's part of the friction torque in slip, sigma (mu_s - mu_k) m g d
  // |s| exp(-(|xdot| / v_s)^delta), given |s| (0 without Stribeck) [N m].
  double StribeckTorque(double abs_s, double w) const {
    if (!stribeck) return 0.0;
    const double u = stribeck_scale * abs_s * (sigma * w);
    // Past the cutoff the factor is 0 (friction.h); no pow for it either.
    if (!(std::fabs(u) <= stribeck_cutoff)) return 0.0;
    return stribeck_torque * abs_s * StribeckFactor(u, stribeck_exponent);
  }
  // The viscous cart friction's torque c_v d^2 s^2 omega [N m].
  double ViscousCartTorque(double s, double w) const { return cvd2 * (s * s) * w; }

  // Source voltage [V]; the paper's sine inline (the hot path).
  double Voltage(double t) const {
    return sine_ ? v0_ + v1_ * internal::Sin(omega_v_ * t) : (*voltage_)(t);
  }

  // y' = f(t, y) in the current mode.
  void Rhs(double t, const double* y, double* dy) const {
    if (mode == Mode::kStick) {
      dy[kAlpha] = 0.0;
      dy[kOmega] = 0.0;
      dy[kCurrent] = (Voltage(t) - r * y[kCurrent]) / l;  // Eq. (12)
      return;
    }
    double s, co;
    internal::SinCos(y[kAlpha], &s, &co);
    SlipRhs(t, y, s, co, dy);
  }

  SinCosBase Base(const double* y0) const {
    SinCosBase b;
    internal::SinCos(y0[kAlpha], &b.sin, &b.cos);
    return b;
  }
  // Rhs at y whose angle is the base's angle + d_alpha: short polynomials of
  // the offset instead of a full sin/cos while |d_alpha| <= 0.125.
  void RhsNear(double t, const double* y, const SinCosBase& base, double d_alpha,
               double* dy) const {
    if (mode == Mode::kStick || !(std::fabs(d_alpha) <= 0.125)) {
      Rhs(t, y, dy);
      return;
    }
    double s, co;
    internal::SinCosNear(base.sin, base.cos, d_alpha, &s, &co);
    SlipRhs(t, y, s, co, dy);
  }

 private:
  // Slip field given s = sin(alpha), co = cos(alpha). Grouped so that the
  // terms not depending on alpha are ready before sin/cos, and 1 / J(alpha)
  // overlaps the rest: alpha -> sin/cos -> omega' is the critical path of
  // every Runge-Kutta stage.
  void SlipRhs(double t, const double* y, double s, double co, double* dy) const {
    const double c = y[kCurrent];
    const double w = y[kOmega];
    const double drive = k_e * c - b_m * w;
    const double w_term = quadratic ? md2 * w * w : md2 * w;  // centripetal / (s co)
    const double inv_inertia = 1.0 / (j_m + md2 * s * s);
    const double abs_s = split_half_turns ? s_sign * s : std::fabs(s);
    double friction = friction_torque * abs_s;  // sigma mu m g d |s|
    if (extra_terms) friction += StribeckTorque(abs_s, w) + ViscousCartTorque(s, w);
    dy[kAlpha] = w;
    dy[kOmega] = (drive - ((s * co) * w_term + friction)) * inv_inertia;
    dy[kCurrent] = (Voltage(t) - r * c - k_e * w) / l;  // Eq. (9)
  }

  const VoltageProfile* voltage_{nullptr};
  bool sine_{false};
  double v0_{0.0}, v1_{0.0}, omega_v_{0.0};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_FLOW_H_
