// Internal: root location for the native steppers (DOP853 and the
// closed-form stick arc): the signs of the current location's witnesses,
// their directions, and where the first one crosses, with the semantics of
// SUNDIALS' root finding:
//   - direction +1 triggers only when a witness rises through 0, -1 only
//     when it falls, 0 either way;
//   - a witness that is exactly 0 at the start of an arc (omega = 0 when
//     slip starts) does not fire there; its sign is the one it has just after
//     the start (evaluated at a small offset into the first step), so an arc
//     that leaves 0 and returns within the first step is still caught;
//   - a crossing is located by the Illinois variant of regula falsi on the
//     stepper's continuous representation of the step, to a few ulp in t,
//     and reported at the end of the final bracket past the crossing. Each
//     iterate is at least tol inside the bracket: once one end's witness is
//     at rounding level the secant point falls within an ulp of that end,
//     and a step of tol closes the bracket (a midpoint there would bisect
//     down to tol; the evaluations per root: docs/performance.md).
#ifndef STICKSLIP_SRC_INTEGRATORS_GUARD_LOCATOR_H_
#define STICKSLIP_SRC_INTEGRATORS_GUARD_LOCATOR_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "state.h"

namespace stickslip {
namespace internal {

class GuardLocator {
 public:
  // Witness values g[kMaxWitnesses] at the start of an arc.
  void Reset(const double* g) {
    for (int i = 0; i < kMaxWitnesses; ++i) {
      g_[i] = g[i];
      sign_[i] = Sign(g[i]);  // 0: inactive for now
    }
  }
  // The witnesses watched: slots 0..count-1, with their directions.
  void SetWitnesses(int count, const int* directions) {
    count_ = count;
    for (int i = 0; i < count; ++i) dir_[i] = directions[i];
  }

  // g_new: witness values at t_hi, the end of the step [t_lo, t_hi] just
  // taken. guards_at(t, g) evaluates them inside the step. Returns the slot
  // of the first witness to cross (and *t_root), or -1.
  template <class GuardsAt>
  int Check(double t_lo, double t_hi, const double* g_new, GuardsAt&& guards_at,
            double* t_root, long* evaluations) {
    int found = -1;
    double t_found = std::numeric_limits<double>::infinity();
    for (int i = 0; i < count_; ++i) {
      double lo = t_lo;
      if (sign_[i] == 0.0) {
        // Zero at the start of the arc: its sign is the one it takes just
        // after (as SUNDIALS looks at t0 + a small offset), so that an arc
        // that leaves 0 and comes back within the first step is not missed.
        const double offset = std::max(1e-9 * (t_hi - t_lo),
                                       100.0 * kEps * (std::fabs(t_lo) + (t_hi - t_lo)));
        if (offset < t_hi - t_lo) {
          double g[kMaxWitnesses];
          guards_at(t_lo + offset, g);
          ++*evaluations;
          if (g[i] != 0.0) {
            sign_[i] = Sign(g[i]);
            g_[i] = g[i];
            lo = t_lo + offset;
          }
        }
        if (sign_[i] == 0.0) {  // still 0 (or no room): take the end's sign
          sign_[i] = Sign(g_new[i]);
          continue;
        }
      }
      const double s_new = Sign(g_new[i]);
      const double s_old = sign_[i];
      if (s_new == s_old) continue;
      const int direction = s_old < 0 ? +1 : -1;  // rising or falling through 0
      if (dir_[i] != 0 && dir_[i] != direction) {
        if (s_new != 0.0) sign_[i] = s_new;
        continue;
      }
      const double tr = Bracket(i, lo, t_hi, g_[i], g_new[i], guards_at, evaluations);
      if (tr < t_found) {
        t_found = tr;
        found = i;
      }
    }
    // Element by element, unrolled: std::copy of the 4 slots is a memcpy
    // call (docs/performance.md, "Cost of the friction laws").
#pragma GCC unroll 4
    for (int i = 0; i < kMaxWitnesses; ++i) g_[i] = g_new[i];
    if (found >= 0) *t_root = t_found;
    return found;
  }

 private:
  static constexpr double kEps = std::numeric_limits<double>::epsilon();
  static double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

  template <class GuardsAt>
  static double Bracket(int i, double lo, double hi, double g_lo, double g_hi,
                        GuardsAt&& guards_at, long* evaluations) {
    if (g_hi == 0.0) return hi;
    const double tol = 4.0 * kEps * std::max(std::fabs(hi), 1.0);
    double g[kMaxWitnesses];
    int side = 0;
    for (int it = 0; it < 100 && hi - lo > tol; ++it) {
      double tm = hi - g_hi * (hi - lo) / (g_hi - g_lo);
      if (!(tm == tm) || hi - lo <= 2.0 * tol) {  // NaN, or no room for tol each side
        tm = 0.5 * (lo + hi);
      } else {
        tm = std::min(std::max(tm, lo + tol), hi - tol);
      }
      guards_at(tm, g);
      ++*evaluations;
      const double gm = g[i];
      if (gm == 0.0) return tm;
      if (Sign(gm) == Sign(g_hi)) {
        hi = tm;
        g_hi = gm;
        if (side == +1) g_lo *= 0.5;  // Illinois: the same end moved twice
        side = +1;
      } else {
        lo = tm;
        g_lo = gm;
        if (side == -1) g_hi *= 0.5;
        side = -1;
      }
    }
    return hi;
  }

  double g_[kMaxWitnesses]{}, sign_[kMaxWitnesses]{};
  int dir_[kMaxWitnesses]{};
  int count_{0};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_GUARD_LOCATOR_H_
