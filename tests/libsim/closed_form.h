// Closed-form solutions used as oracles (docs/checks.md).
#ifndef STICKSLIP_TESTS_CLOSED_FORM_H_
#define STICKSLIP_TESTS_CLOSED_FORM_H_

#include <cmath>
#include <complex>
#include <functional>

#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace testing {

// Current in stick (paper Eq. 12): l c' + r c = v0 + v1 sin(w t), c(t0) = c0.
// c(t) = c_p(t) + (c0 - c_p(t0)) exp(-(r/l)(t - t0)), with the periodic
// particular solution c_p = v0/r + v1 (r sin wt - l w cos wt) / (r^2 + l^2 w^2).
inline double StickCurrent(const ModelParameters& p, const VoltageProfile& v,
                           double t0, double c0, double t) {
  const double w = v.omega_v;
  const double den = p.r * p.r + p.l * p.l * w * w;
  auto cp = [&](double s) {
    return v.v0 / p.r + v.v1 * (p.r * std::sin(w * s) - p.l * w * std::cos(w * s)) / den;
  };
  return cp(t) + (c0 - cp(t0)) * std::exp(-(p.r / p.l) * (t - t0));
}

// First t in (t0, t_max] where g changes sign, by a scan with step h and
// bisection to machine precision; returns NaN if there is none.
inline double FirstRoot(const std::function<double(double)>& g, double t0,
                        double t_max, double h) {
  double a = t0, ga = g(t0);
  for (double b = t0 + h; b <= t_max + h; b += h) {
    const double gb = g(b);
    if ((ga < 0) != (gb < 0)) {
      for (int i = 0; i < 200 && b - a > 1e-15 * (1 + std::fabs(b)); ++i) {
        const double m = 0.5 * (a + b);
        if ((g(m) < 0) == (ga < 0)) a = m; else b = m;
      }
      return 0.5 * (a + b);
    }
    a = b;
    ga = gb;
  }
  return std::nan("");
}

// Decoupled linear limit (d = 0): x = (c, omega), x' = A x + B v(t),
//   A = [[-r/l, -k_e/l], [k_e/j_m, -b_m/j_m]], B = (1/l, 0),
//   v = v0 + v1 sin(w t).
// x(t) = e^{At} (x0 - x_p(0)) + x_p(t), with x_p the steady response
//   x_p(t) = -A^{-1} B v0 + Im[(i w I - A)^{-1} B v1 e^{i w t}],
// and alpha(t) = alpha0 + int_0^t omega.
struct LinearMotorState {
  double c, omega, alpha;
};

inline LinearMotorState LinearMotor(const ModelParameters& p, const VoltageProfile& v,
                                    double alpha0, double c0, double omega0, double t) {
  using C = std::complex<double>;
  const double a11 = -p.r / p.l, a12 = -p.k_e / p.l;
  const double a21 = p.k_e / p.j_m, a22 = -p.b_m / p.j_m;
  const double w = v.omega_v;
  // Constant part: x_c = -A^{-1} B v0.
  const double det = a11 * a22 - a12 * a21;
  const double b1 = v.v0 / p.l;
  const double xc1 = -(a22 * b1) / det, xc2 = -(-a21 * b1) / det;
  // Sinusoidal part: z = (i w I - A)^{-1} B v1.
  const C m11 = C(0, w) - a11, m12 = -a12, m21 = -a21, m22 = C(0, w) - a22;
  const C mdet = m11 * m22 - m12 * m21;
  const C bb = v.v1 / p.l;
  const C z1 = m22 * bb / mdet, z2 = -m21 * bb / mdet;
  auto xp = [&](double s, double* x1, double* x2) {
    const C e = std::exp(C(0, w * s));
    *x1 = xc1 + std::imag(z1 * e);
    *x2 = xc2 + std::imag(z2 * e);
  };
  double p1, p2;
  xp(0.0, &p1, &p2);
  const double d1 = c0 - p1, d2 = omega0 - p2;
  // e^{At} d by eigen-decomposition (real distinct eigenvalues here).
  const double tr = a11 + a22;
  const double disc = std::sqrt(tr * tr / 4 - det);
  const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
  // Sylvester: e^{At} = [(A - l2 I) e^{l1 t} - (A - l1 I) e^{l2 t}] / (l1 - l2).
  auto expm_apply = [&](double e1, double e2, double* y1, double* y2) {
    const double k1 = e1 / (l1 - l2), k2 = e2 / (l1 - l2);
    *y1 = k1 * ((a11 - l2) * d1 + a12 * d2) - k2 * ((a11 - l1) * d1 + a12 * d2);
    *y2 = k1 * (a21 * d1 + (a22 - l2) * d2) - k2 * (a21 * d1 + (a22 - l1) * d2);
  };
  double h1, h2;
  expm_apply(std::exp(l1 * t), std::exp(l2 * t), &h1, &h2);
  // int_0^t e^{As} d ds: same formula with (e^{l t} - 1) / l.
  double i1, i2;
  expm_apply(std::expm1(l1 * t) / l1, std::expm1(l2 * t) / l2, &i1, &i2);
  double q1, q2;
  xp(t, &q1, &q2);
  // int_0^t omega_p = xc2 t + Im[z2 (e^{iwt} - 1) / (i w)].
  const double int_wp =
      xc2 * t + std::imag(z2 * (std::exp(C(0, w * t)) - 1.0) / C(0, w));
  return {h1 + q1, h2 + q2, alpha0 + i2 + int_wp};
}

}  // namespace testing
}  // namespace stickslip

#endif  // STICKSLIP_TESTS_CLOSED_FORM_H_
