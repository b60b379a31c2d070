// Internal: sin and cos of one argument together, without a libm call.
//
// sin/cos are more than half the cost of the slip right-hand side
// (shared/spec/performance.md). This is the classic fdlibm scheme: reduce
// x by multiples of pi/2 with a three-part Cody-Waite constant (exact for
// |x| < 2^19, far beyond the few thousand radians a run turns through), then
// evaluate fdlibm's minimax kernels on [-pi/4, pi/4] (error < 1 ulp of the
// reduced argument). Larger |x| and non-finite x fall back to std::sin/cos.
// Being plain arithmetic, it gives the same bits on every machine and libm.
// tests/libsim/dop853_test.cc compares it with std::sin/cos.
#ifndef STICKSLIP_SRC_FAST_TRIG_H_
#define STICKSLIP_SRC_FAST_TRIG_H_

#include <cmath>

namespace stickslip {
namespace internal {

inline void SinCos(double x, double* sin_x, double* cos_x) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  // pi/2 = kPio2_1 + kPio2_2 + kPio2_3 (33 + 33 + 53 bits; fdlibm's pio2_1..3).
  constexpr double kPio2_1 = 1.57079632673412561417e+00;
  constexpr double kPio2_2 = 6.07710050630396597660e-11;
  constexpr double kPio2_3 = 2.02226624871116645580e-21;
  if (!(std::fabs(x) < 524288.0)) {  // 2^19, or NaN / inf
    *sin_x = std::sin(x);
    *cos_x = std::cos(x);
    return;
  }
  // Round x * 2/pi to the nearest integer (|k| < 2^19: the product k * kPio2_1
  // is exact because kPio2_1 has 33 significant bits).
  constexpr double kShifter = 6755399441055744.0;  // 1.5 * 2^52
  const double kd = (x * kTwoOverPi + kShifter) - kShifter;
  const long k = static_cast<long>(kd);
  const double r = ((x - kd * kPio2_1) - kd * kPio2_2) - kd * kPio2_3;
  const double z = r * r;
  // fdlibm __kernel_sin / __kernel_cos coefficients.
  const double s = r + r * z *
                           (-1.66666666666666324348e-01 +
                            z * (8.33333333332248946124e-03 +
                                 z * (-1.98412698298579493134e-04 +
                                      z * (2.75573137070700676789e-06 +
                                           z * (-2.50507602534068634195e-08 +
                                                z * 1.58969099521155010221e-10)))));
  const double c = 1.0 - 0.5 * z +
                   z * z *
                       (4.16666666666666019037e-02 +
                        z * (-1.38888888888741095749e-03 +
                             z * (2.48015872894767294178e-05 +
                                  z * (-2.75573143513906633035e-07 +
                                       z * (2.08757232129817482790e-09 +
                                            z * -1.13596475577881948265e-11)))));
  switch (k & 3) {
    case 0: *sin_x = s;  *cos_x = c;  break;
    case 1: *sin_x = c;  *cos_x = -s; break;
    case 2: *sin_x = -s; *cos_x = -c; break;
    default: *sin_x = -c; *cos_x = s; break;
  }
}

inline double Sin(double x) {
  double s, c;
  SinCos(x, &s, &c);
  return s;
}

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_FAST_TRIG_H_
