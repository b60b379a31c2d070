// Internal: sin and cos of one argument together, without a libm call.
//
// sin/cos sit on the critical path of every Runge-Kutta stage of the slip
// right-hand side (docs/performance.md, "The critical path of a stage").
// This is the classic fdlibm scheme: reduce x by multiples of pi/2 with a
// two-part Cody-Waite constant (to < 4e-21 for |x| < 2^19, far beyond the
// few thousand radians a run turns through), then evaluate fdlibm's minimax
// kernels on [-pi/4, pi/4] (error < 1 ulp of the reduced argument). Larger
// |x| and non-finite x fall back to std::sin/cos.
// Being plain arithmetic, it gives the same bits on every machine and libm.
// tests/libsim/dop853_test.cc compares it with std::sin/cos.
#ifndef STICKSLIP_SRC_FAST_TRIG_H_
#define STICKSLIP_SRC_FAST_TRIG_H_

#include <cmath>

namespace stickslip {
namespace internal {

inline void SinCos(double x, double* sin_x, double* cos_x) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  // pi/2 = kPio2_1 + kPio2_1t: 33 significant bits + the rounded tail
  // (fdlibm's pio2_1, pio2_1t). For |k| < 2^19 the product k * kPio2_1 is
  // exact and the tail's rounding contributes < |k| 2^-53 6.1e-11 < 4e-21.
  constexpr double kPio2_1 = 1.57079632673412561417e+00;
  constexpr double kPio2_1t = 6.07710050650619224932e-11;
  if (!(std::fabs(x) < 524288.0)) {  // 2^19, or NaN / inf
    *sin_x = std::sin(x);
    *cos_x = std::cos(x);
    return;
  }
  // Round x * 2/pi to the nearest integer.
  constexpr double kShifter = 6755399441055744.0;  // 1.5 * 2^52
  const double kd = (x * kTwoOverPi + kShifter) - kShifter;
  const long k = static_cast<long>(kd);
  const double r = (x - kd * kPio2_1) - kd * kPio2_1t;
  const double z = r * r, z2 = z * z, z4 = z2 * z2;
  // fdlibm __kernel_sin / __kernel_cos coefficients, evaluated by Estrin's
  // scheme (three levels instead of Horner's six: this sits on the critical
  // path of every right-hand side).
  const double ps = (-1.66666666666666324348e-01 + z * 8.33333333332248946124e-03) +
                    z2 * (-1.98412698298579493134e-04 + z * 2.75573137070700676789e-06) +
                    z4 * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10);
  const double pc = (4.16666666666666019037e-02 + z * -1.38888888888741095749e-03) +
                    z2 * (2.48015872894767294178e-05 + z * -2.75573143513906633035e-07) +
                    z4 * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11);
  const double s = r + (r * z) * ps;
  const double c = (1.0 - 0.5 * z) + z2 * pc;
  switch (k & 3) {
    case 0: *sin_x = s;  *cos_x = c;  break;
    case 1: *sin_x = c;  *cos_x = -s; break;
    case 2: *sin_x = -s; *cos_x = -c; break;
    default: *sin_x = -c; *cos_x = s; break;
  }
}

// sin and cos of x0 + d from s0 = sin x0, c0 = cos x0 and a small offset
// |d| <= 0.125 (a Runge-Kutta stage's angle relative to the step's start):
// angle addition with Taylor polynomials of sin d, cos d (truncation
// < 0.125^11 / 11! = 3e-18 and 0.125^12 / 12! = 2e-20), about half the
// latency of SinCos. Callers check |d|.
inline void SinCosNear(double s0, double c0, double d, double* sin_x, double* cos_x) {
  const double z = d * d, z2 = z * z, z4 = z2 * z2;
  // sin d = d (1 - z/6 + z^2/120 - z^3/5040 + z^4/362880), Estrin
  const double sd = d + (d * z) * ((-1.0 / 6.0 + z * (1.0 / 120.0)) +
                                   z2 * (-1.0 / 5040.0 + z * (1.0 / 362880.0)));
  // cos d - 1 = -z/2 + z^2/24 - z^3/720 + z^4/40320 - z^5/3628800
  const double cm1 = z * (-0.5 + z * (1.0 / 24.0)) +
                     z2 * z * (-1.0 / 720.0 + z * (1.0 / 40320.0)) +
                     z4 * z * (-1.0 / 3628800.0);
  *sin_x = s0 + (s0 * cm1 + c0 * sd);
  *cos_x = c0 + (c0 * cm1 - s0 * sd);
}

inline double Sin(double x) {
  double s, c;
  SinCos(x, &s, &c);
  return s;
}

inline double Cos(double x) {
  double s, c;
  SinCos(x, &s, &c);
  return c;
}

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_FAST_TRIG_H_
