// Internal: the native Taylor-series integrator of slip (Method::kTaylor,
// the default method) behind the Integrator seam (integrator.h).
//
// Maths. Inside one slip location (a direction sigma and a half turn with
// |sin alpha| = s_sign sin alpha, flow.h) the field is analytic, and the
// solution through (t0, y0) is its Taylor polynomial of degree p,
//     y(t0 + tau) = sum_{k=0..p} y_k tau^k,
// with the coefficients y_k of alpha, omega (w) and c from recurrences on
// the series of the auxiliary functions S = sin alpha, C = cos alpha,
// P = S^2, J = j_m + m d^2 P and F = omega' (u * v: Cauchy product):
//     alpha_{k+1} = w_k / (k+1)
//     (k+1) S_{k+1} =  (w * C)_k,   (k+1) C_{k+1} = -(w * S)_k
//     J_0 F_k = k_e c_k - b_m w_k - fr S_k - m d^2 (SC * Om)_k
//               - c_v d^2 (P * w)_k - m d^2 sum_{j=1..k} P_j F_{k-j}
//     w_{k+1} = F_k / (k+1)
//     l (k+1) c_{k+1} = v_k - r c_k - k_e w_k
// where fr = sigma mu_k m g d s_sign, SC = S * C, Om = w * w (the quadratic
// centripetal term; w itself for the paper's printed form), v_k the
// voltage's Taylor coefficients (closed form for a constant, sine or
// Fourier voltage; a piecewise-linear voltage is linear inside a step, which
// never crosses a knot: the hybrid loop stops at knots), and the last sum
// is J * F = N solved for F without a reciprocal series. Per order the terms
// that contain the newest w_k are collected into one coefficient,
//     F_k = G_k - beta_k w_k,
//     beta_k = (b_m + m d^2 (SC_0 e + k P_1) + c_v d^2 P_0) / J_0,
// (e = 2 w_0, or 1 for the printed form), so that G_k is formed while w_k is
// still being computed: the chain from one order to the next is two
// operations long.
//
// Why. The electrical mode (l/r = 0.6 ms) makes every explicit Runge-Kutta
// method's error constants grow like (r h / l)^k, so that DOP853 takes steps
// of ~0.5 ms (docs/performance.md). The Taylor polynomial of the exact
// solution carries that mode exactly up to its truncation, z^(p+1)/(p+1)!
// with z = r h / l: at p = 18 the steps are limited by the mechanics (the
// complex singularity of 1/J(alpha), 0.47/|omega| s away) and reach
// 3-4 ms in slow motion, at about the cost of one DOP853 step each.
//
// Step size (Jorba & Zou 2005): with tol_m = scale_m (atol + rtol' |y_m|)
// and the scaled norms n_j = max_m |y_{m,j}| / tol_m of the last two orders,
//     h = min(n_{p-1}^(-1/(p-1)), n_p^(-1/p)),
// bounded by max_step and by z_max(p) l / r, z_max(p) = 0.9 times the
// stability bound of the truncated exponential (|sum_{k<=p} (-z)^k/k!| <= 1
// on [0, z_max/0.9]), so that rounding-level transients of the fast mode
// never grow. rtol' = kTolFactor rtol (see there). There are no rejected
// steps: the step is chosen before it is taken.
//
// Events: the witnesses are checked at the end of every step (and inside it
// where omega may graze 0, InteriorChecks) and located on the polynomial
// (guard_locator.h), which is as accurate inside the step as at its end: no
// re-step to the root is needed (Capabilities::restep_to_root false), and
// trajectory samples are the polynomial's values.
//
// Deterministic: plain IEEE arithmetic in a fixed order (the two-lane
// vectors are two independent scalar sums), the same bits on every machine.
//
// System must provide, as HybridSystem does,
//   const Flow& flow() const;   // the current location's field (flow.h)
//   void Witnesses(double t, const double* y, double* g) const;
#ifndef STICKSLIP_SRC_INTEGRATORS_TAYLOR_H_
#define STICKSLIP_SRC_INTEGRATORS_TAYLOR_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "fast_trig.h"
#include "flow.h"
#include "integrators/guard_locator.h"
#include "integrators/integrator.h"
#include "stickslip/format.h"
#include "stickslip/voltage.h"

namespace stickslip {
namespace internal {
namespace taylor {

// Highest order the integrator is built for.
constexpr int kMaxOrder = 24;

// The order p for a relative tolerance: the cost of a step grows like p^2
// and its length like rtol^(1/p); the choice at each tolerance is the
// measured best (docs/performance.md, "Order and step").
inline int OrderFor(double rtol) {
  if (rtol >= 1e-6) return 8;
  if (rtol >= 1e-8) return 12;
  if (rtol >= 1e-11) return 18;
  if (rtol >= 1e-13) return 20;
  return 24;
}

// The internal tolerance is kTolFactor times the requested one. The Taylor
// step's local error is about the size of its last terms, i.e. of the
// tolerance, where DOP853's is smaller; with the factor the 30 s stick times
// of the paper's curve are as close to the rtol 1e-12 references as
// DOP853's at the same rtol (docs/accuracy.md).
constexpr double kTolFactor = 0.1;

// z_max(p): 0.9 times the largest z with |sum_{k<=p} (-z)^k / k!| <= 1 on
// [0, z]: the first crossing found by a scan in steps of 0.01 from 0, then
// bisected to 1e-9.
inline double StiffBound(int p) {
  auto stable = [p](double z) {
    double term = 1.0, sum = 1.0;
    for (int k = 1; k <= p; ++k) {
      term *= -z / k;
      sum += term;
    }
    return std::fabs(sum) <= 1.0;
  };
  double lo = 0.0;
  while (lo < 100.0 && stable(lo + 0.01)) lo += 0.01;
  double hi = lo + 0.01;
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return 0.9 * lo;
}

// log2 x for x > 0 to 1.7e-5 absolute, 2^y to 3.6e-6 relative: the step
// size needs few digits (a power 1/7 .. 1/24 of a norm: 5e-6 relative), it
// is on the critical path from one expansion to the next, where std::pow is
// costly (docs/performance.md, "Cost of a step"). log2 from the exponent bits and a degree-5 polynomial in the
// mantissa m - 1, 2^y from the integer part's bits and a degree-4
// polynomial in the fraction (least-squares fits on Chebyshev nodes; Estrin
// form): plain arithmetic, the same result everywhere.
inline double RoughLog2(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int ex = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  bits = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1023} << 52);
  double m;  // in [1, 2)
  std::memcpy(&m, &bits, sizeof m);
  const double t = m - 1.0, t2 = t * t, t4 = t2 * t2;
  return ex + (t * (1.44187978 + t * -0.70886388) + t2 * t * (0.41524096 + t * -0.19351039)) +
         t4 * t * 0.0452655;
}
inline double RoughExp2(double y) {
  if (!(y > -1000.0)) return 0.0;
  if (!(y < 1000.0)) return std::numeric_limits<double>::infinity();
  long n = static_cast<long>(y);  // floor(y)
  if (static_cast<double>(n) > y) --n;
  const double f = y - static_cast<double>(n), f2 = f * f;  // 2^f, f in [0, 1)
  const double ef =
      (1.00000359 + f * 0.69296962) + f2 * ((0.24162116 + f * 0.05171783) + f2 * 0.013684);
  // times 2^n: n + 1023 in [1, 2046] here (|y| < 1000)
  const std::uint64_t scale_bits = static_cast<std::uint64_t>(n + 1023) << 52;
  double scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  return ef * scale;
}
// x^e = 2^(e log2 x) for x > 0.
inline double RoughPow(double x, double e) { return RoughExp2(e * RoughLog2(x)); }

// sin and cos of an angle that advances a little per step (the motor
// angle, the voltage's phase): from the last ones by angle addition
// (SinCosNear, < 4e-16) while the advance is at most 0.125 rad, and afresh
// (SinCos) after every kRefresh such uses and after Reset, so that rounding
// cannot build up (< 16 x 4e-16). The offset x - last is exact (Sterbenz).
class AngleSinCos {
 public:
  static constexpr int kRefresh = 16;
  void Reset() { uses_ = kRefresh; }
  void Get(double x, double* sin_x, double* cos_x) {
    const double d = x - angle_;
    if (uses_ < kRefresh && std::fabs(d) <= 0.125) {
      double s, c;
      SinCosNear(sin_, cos_, d, &s, &c);
      sin_ = s;
      cos_ = c;
      ++uses_;
    } else {
      SinCos(x, &sin_, &cos_);
      uses_ = 0;
    }
    angle_ = x;
    *sin_x = sin_;
    *cos_x = cos_;
  }

 private:
  double angle_{0.0}, sin_{0.0}, cos_{1.0};
  int uses_{kRefresh};
};

// 1/k for k = 0 (unused) .. kMaxOrder + 1.
struct Reciprocals {
  double v[kMaxOrder + 2];
  constexpr Reciprocals() : v{} {
    for (int k = 1; k < kMaxOrder + 2; ++k) v[k] = 1.0 / k;
  }
};
inline constexpr Reciprocals kReciprocals{};

// The voltage's Taylor coefficients v_0..v_p at t0: v(t0 + tau) =
// sum v_k tau^k (out: kMaxOrder + 1 entries). A piecewise-linear table is
// linear on [t0, t_end] (t_end: the next knot or the horizon, the step's
// stop time): its slope is the difference quotient over that interval, not
// the derivative at t0, which a knot time rounded to just below the knot
// would take from the segment before. The order is a template parameter
// (VoltageSeries dispatches on it): the loops over k then unroll.
template <int P>
inline void VoltageSeriesOrder(const VoltageProfile& v, double t0, double t_end, double* out,
                               AngleSinCos* phase, const double* sine_factors) {
  constexpr int p = P;
  for (int k = 0; k <= p; ++k) out[k] = 0.0;
  switch (v.kind) {
    case VoltageKind::kConstant:
      out[0] = v.v0;
      return;
    case VoltageKind::kPiecewiseLinear:
      out[0] = v(t0);
      if (p >= 1) {
        out[1] = std::isfinite(t_end) && t_end > t0 ? (v(t_end) - out[0]) / (t_end - t0)
                                                     : v.Derivative(t0);
      }
      return;
    case VoltageKind::kSine:
    case VoltageKind::kFourier:
      break;
  }
  // Harmonic h (frequency W = h omega_v) with amplitudes A cos + B sin:
  // the k-th coefficient is W^k / k! times the k-th derivative's phase,
  // A cos(th + k pi/2) + B sin(th + k pi/2), th = W t0.
  const bool sine = v.kind == VoltageKind::kSine;
  const size_t harmonics = sine ? 1 : std::max(v.a.size(), v.b.size());
  double s1, c1;
  if (phase != nullptr) {
    phase->Get(v.omega_v * t0, &s1, &c1);
  } else {
    SinCos(v.omega_v * t0, &s1, &c1);
  }
  double sh = s1, ch = c1;  // sin, cos of h omega_v t0 by angle addition
  for (size_t h = 0; h < harmonics; ++h) {
    const double A = sine ? 0.0 : (h < v.a.size() ? v.a[h] : 0.0);
    const double B = sine ? v.v1 : (h < v.b.size() ? v.b[h] : 0.0);
    const double W = static_cast<double>(h + 1) * v.omega_v;
    // phases k = 0, 1, 2, 3 (mod 4): A c + B s, -A s + B c, and their negatives
    const double ph0 = A * ch + B * sh, ph1 = B * ch - A * sh;
    const double pattern[4] = {ph0, ph1, -ph0, -ph1};
    if (sine && sine_factors != nullptr) {  // the chain of products off the critical path
#pragma GCC unroll 32
      for (int k = 0; k <= p; ++k) out[k] += pattern[k & 3] * sine_factors[k];
    } else {
      double fac = 1.0;
#pragma GCC unroll 32
      for (int k = 0; k <= p; ++k) {
        out[k] += pattern[k & 3] * fac;
        fac *= W * kReciprocals.v[k + 1];
      }
    }
    const double cn = ch * c1 - sh * s1;
    sh = sh * c1 + ch * s1;
    ch = cn;
  }
  out[0] += v.v0;
}

// sine_factors (optional): SineFactors(v.omega_v), for a sine voltage.
inline void VoltageSeries(const VoltageProfile& v, double t0, double t_end, int p,
                          double* out, AngleSinCos* phase = nullptr,
                          const double* sine_factors = nullptr) {
  switch (p) {
    case 8: VoltageSeriesOrder<8>(v, t0, t_end, out, phase, sine_factors); break;
    case 12: VoltageSeriesOrder<12>(v, t0, t_end, out, phase, sine_factors); break;
    case 16: VoltageSeriesOrder<16>(v, t0, t_end, out, phase, sine_factors); break;
    case 18: VoltageSeriesOrder<18>(v, t0, t_end, out, phase, sine_factors); break;
    case 20: VoltageSeriesOrder<20>(v, t0, t_end, out, phase, sine_factors); break;
    default: VoltageSeriesOrder<kMaxOrder>(v, t0, t_end, out, phase, sine_factors); break;
  }
}

// W^k / k!, k = 0..kMaxOrder (out: kMaxOrder + 1 entries), by the products
// VoltageSeriesOrder takes without the table (the same bits).
inline void SineFactors(double w, double* out) {
  double fac = 1.0;
  for (int k = 0; k <= kMaxOrder; ++k) {
    out[k] = fac;
    fac *= w * kReciprocals.v[k + 1];
  }
}

}  // namespace taylor

template <class System>
class TaylorIntegrator : public Integrator {
 public:
  static constexpr int kN = kStateSize;
  static constexpr int kMaxOrder = taylor::kMaxOrder;

  explicit TaylorIntegrator(const System* system)
      : Integrator(Capabilities{/*closed_form_stick=*/true, /*splits_half_turns=*/true,
                                /*restep_to_root=*/false, /*restart_at_kinks=*/false}),
        system_(system) {}

  void BeginRun(const Scenario& scenario, const SimulatorOptions& o) override {
    ForgetRun();
    rtol_ = taylor::kTolFactor * o.rtol;
    atol_ = taylor::kTolFactor * o.atol;
    max_step_ = o.max_step > 0 ? o.max_step : kInf;
    scale_[kAlpha] = scale_[kOmega] = 1.0;
    scale_[kCurrent] = o.CurrentToleranceScale();
    p_ = taylor::OrderFor(o.rtol);
    z_max_ = StiffBoundCached(p_);
    lambda_ = scenario.model.r / scenario.model.l;
    voltage_ = &scenario.voltage;
    taylor::SineFactors(voltage_->omega_v, sine_factors_);
    root_index_ = -1;
    angle_.Reset();
    phase_.Reset();
  }

  bool Start(double t0, const double* y) override {
    CountStart();
    nst_ = nfe_ = nge_ = 0;
    t_ = t_old_ = t0;
    std::copy(y, y + kN, y_);
    double g[kMaxWitnesses];
    system_->Witnesses(t_, y_, g);
    ++nge_;
    guards_.Reset(g);
    t_stop_ = kInf;
    have_step_ = false;
    angle_.Reset();  // a restart may have moved the state (a reset, a re-step)
    phase_.Reset();
    return true;
  }
  void SetStopTime(double t_stop) override { t_stop_ = t_stop; }
  void SetWitnesses(int count, const int* crossings) override {
    guards_.SetWitnesses(count, crossings);
  }

  StepStatus Step(double, double* y, double* t_ret) override {
    Expand(t_, y_);
    ++nfe_;
    double h = StepSize();
    bool last = false;
    if (t_ + 1.01 * h >= t_stop_) {  // hit the stop time exactly, no sliver step
      h = t_stop_ - t_;
      last = true;
    }
    if (!(h > 16.0 * kEps * std::max(1.0, std::fabs(t_)))) {
      error_ = "taylor: step size " + FormatNumber(h) + " too small at t = " + FormatNumber(t_);
      return StepStatus::kError;
    }
    t_old_ = t_;
    std::copy(y_, y_ + kN, y_old_);
    h_last_ = h;
    Eval(h, y_);
    if (!(std::isfinite(y_[kAlpha]) && std::isfinite(y_[kOmega]) &&
          std::isfinite(y_[kCurrent]))) {
      error_ = "taylor: the solution left the finite numbers at t = " + FormatNumber(t_old_);
      return StepStatus::kError;
    }
    t_ = last ? t_stop_ : t_old_ + h;
    have_step_ = true;
    ++nst_;
    auto guards_at = [this](double t, double* g) {
      double ym[kN];
      Eval(t - t_old_, ym);
      system_->Witnesses(t, ym, g);
    };
    // The witnesses are checked at the step's end, and before it at the
    // interior points where omega might touch 0 and return (InteriorChecks).
    double checks[kMaxChecks];
    const int n_checks = InteriorChecks(h, checks);
    double t_root = 0.0;
    int found = -1;
    double t_lo = t_old_;
    for (int i = 0; i <= n_checks && found < 0; ++i) {
      double g[kMaxWitnesses];
      const double t_hi = i < n_checks ? t_old_ + checks[i] : t_;
      if (i < n_checks) {
        guards_at(t_hi, g);
      } else {
        system_->Witnesses(t_, y_, g);
      }
      ++nge_;
      found = guards_.Check(t_lo, t_hi, g, guards_at, &t_root, &nge_);
      t_lo = t_hi;
    }
    if (found >= 0) {
      root_index_ = found;
      Eval(t_root - t_old_, y);
      *t_ret = t_root;
      return StepStatus::kRoot;
    }
    std::copy(y_, y_ + kN, y);
    *t_ret = t_;
    return t_ == t_stop_ ? StepStatus::kStopTime : StepStatus::kStep;
  }

  // The polynomial of the last step, anywhere in it.
  // The step's ends are returned as stored (bit for bit).
  bool Interpolate(double t, double* y) override {
    return InterpolateInStep(have_step_, t_old_, t_, h_last_, y_, t, y, [this](double s, double* out) {
      if (s == t_) {
        std::copy(y_, y_ + kN, out);
      } else if (s == t_old_) {
        std::copy(y_old_, y_old_ + kN, out);
      } else {
        Eval(s - t_old_, out);
      }
    });
  }
  double LastStepStart() override { return have_step_ ? t_old_ : t_; }
  int RootIndex() override { return root_index_; }
  // Steps are several times DOP853's: the energy ledger integrates them
  // with 8 Gauss points (exact to degree 15) instead of 3.
  int QuadratureNodes() const override { return 8; }

  // For tests: the order and the coefficients y_{m,k} of the last expansion.
  int order() const { return p_; }
  double coefficient(int m, int k) const { return x_[m][k]; }
  // For tests: expands at (t0, y0) in the system's current location.
  void ExpandAt(double t0, const double* y0) { Expand(t0, y0); }

 private:
  typedef double V2 __attribute__((vector_size(16)));
  // A sum of V2 terms in four interleaved partial sums: term j goes to sum
  // j mod 4 (j known at compile time in the unrolled loops), the total is
  // (s0 + s1) + (s2 + s3).
  struct Sum4 {
    V2 s0{0.0, 0.0}, s1{0.0, 0.0}, s2{0.0, 0.0}, s3{0.0, 0.0};
    void Add(int j, V2 t) {
      switch (j % 4) {
        case 0: s0 += t; break;
        case 1: s1 += t; break;
        case 2: s2 += t; break;
        default: s3 += t;
      }
    }
    V2 Total() const { return (s0 + s1) + (s2 + s3); }
  };

  void Harvest(IntegratorStats* s) override {
    s->steps += nst_;
    s->rhs_evaluations += nfe_;  // expansions
    s->root_evaluations += nge_;
  }

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kEps = std::numeric_limits<double>::epsilon();

  static double StiffBoundCached(int p) {
    static const double bounds[5] = {taylor::StiffBound(8), taylor::StiffBound(12),
                                     taylor::StiffBound(18), taylor::StiffBound(20),
                                     taylor::StiffBound(24)};
    switch (p) {
      case 8: return bounds[0];
      case 12: return bounds[1];
      case 18: return bounds[2];
      case 20: return bounds[3];
      default: return bounds[4];
    }
  }

  void Expand(double t0, const double* y0) {
    x_[kAlpha][0] = y0[kAlpha];
    x_[kOmega][0] = y0[kOmega];
    x_[kCurrent][0] = y0[kCurrent];
    taylor::VoltageSeries(*voltage_, t0, t_stop_, p_, v_, &phase_, sine_factors_);
    switch (p_) {
      case 8: ExpandOrder<8>(); break;
      case 12: ExpandOrder<12>(); break;
      case 18: ExpandOrder<18>(); break;
      case 20: ExpandOrder<20>(); break;
      default: ExpandOrder<24>(); break;
    }
  }

  // The recurrences of the header comment, orders 0..P, into x_.
  template <int P>
  void ExpandOrder() {
    const Flow& f = system_->flow();
    const double* inv = taylor::kReciprocals.v;
    const double md2 = f.md2, ke = f.k_e, bm = f.b_m, cvd2 = f.cvd2;
    const double fr = f.friction_torque * f.s_sign;
    const double r_l = f.r / f.l, ke_l = f.k_e / f.l, il = 1.0 / f.l;
    const bool quadratic = f.quadratic, viscous = cvd2 > 0.0;
    double w[P + 1], c[P + 1];
    V2 cs[P + 1];   // (C_i, S_i)
    V2 wb[P + 1];   // (w_i, w_i)
    V2 sb[P + 1];   // (S_i, S_i)
    V2 scp[P + 1];  // (SC_i, P_i)
    V2 of[P + 1];   // (Om_i, F_i)
    double pw[P + 1];  // P_i for the viscous sum
    w[0] = x_[kOmega][0];
    c[0] = x_[kCurrent][0];
    double s0, c0;
    angle_.Get(x_[kAlpha][0], &s0, &c0);
    cs[0] = V2{c0, s0};
    wb[0] = V2{w[0], w[0]};
    sb[0] = V2{s0, s0};
    const double p0 = s0 * s0, sc0 = s0 * c0;
    scp[0] = V2{sc0, p0};
    pw[0] = p0;
    const double q0 = 1.0 / (f.j_m + md2 * p0);
    const double om0 = quadratic ? w[0] * w[0] : w[0];
    const double f0 = (ke * c[0] - bm * w[0] - fr * s0 - md2 * (sc0 * om0) -
                       (viscous ? cvd2 * (p0 * w[0]) : 0.0)) * q0;
    of[0] = V2{om0, f0};
    double om_last = om0;  // Om of the last order
    w[1] = f0;
    c[1] = v_[0] * il - r_l * c[0] - ke_l * w[0];
    wb[1] = V2{w[1], w[1]};
    // P_1 = 2 S_0 S_1 = 2 S_0 C_0 w_0; e w_k is the part of Om_k linear in w_k.
    const double p1 = 2.0 * sc0 * w[0];
    const double e = quadratic ? 2.0 * w[0] : 1.0;
    const double q0md2 = q0 * md2;
#pragma GCC unroll 32
    for (int k = 1; k < P; ++k) {
      // (S_k, C_k) = (w * (C, -S))_{k-1} / k
      // (Every sum is taken in four interleaved partial sums, the newest
      // terms last: a serial sum of k terms is the recurrences' critical
      // path, docs/performance.md.)
      Sum4 sa;
#pragma GCC unroll 32
      for (int j = 0; j + 1 < k; ++j) sa.Add(j, wb[j] * cs[k - 1 - j]);
      V2 a = sa.Total();
      a += wb[k - 1] * cs[0];
      const double sk = a[0] * inv[k], ck = -a[1] * inv[k];
      cs[k] = V2{ck, sk};
      sb[k] = V2{sk, sk};
      // (SC_k, P_k) = (S * (C, S))_k
      // (the terms of S_k, C_k last: they are the newest)
      Sum4 sb4;
#pragma GCC unroll 32
      for (int j = 1; j < k; ++j) sb4.Add(j, sb[j] * cs[k - j]);
      V2 b = sb4.Total();
      b += sb[0] * cs[k];
      b += sb[k] * cs[0];
      scp[k] = b;
      pw[k] = b[1];
      // The part of Om_k = (w * w)_k without w_k: sum_{j=1..k-1} w_j w_{k-j},
      // symmetric (pairs j, k-j twice, the middle once).
      double om_rest = 0.0;
      if (quadratic) {
        double pair0 = 0.0, pair1 = 0.0;
#pragma GCC unroll 32
        for (int j = 1; 2 * j < k; ++j) {
          if (j & 1) pair0 += w[j] * w[k - j]; else pair1 += w[j] * w[k - j];
        }
        om_rest = 2.0 * (pair0 + pair1);
        if ((k & 1) == 0) om_rest += w[k / 2] * w[k / 2];
      }
      // (sum_{j=1..k} SC_j Om_{k-j}, sum_{j=2..k} P_j F_{k-j}); the j = 1
      // term (Om_{k-1}, from the last order) last, from a register.
      Sum4 sg;
#pragma GCC unroll 32
      for (int j = 2; j <= k; ++j) sg.Add(j, scp[j] * of[k - j]);
      V2 g = sg.Total();
      g += V2{scp[1][0] * om_last, 0.0};
      double visc = 0.0;
      if (viscous) {
#pragma GCC unroll 32
        for (int j = 1; j <= k; ++j) visc += pw[j] * w[k - j];
      }
      // F_k = G_k - beta_k w_k
      const double gk = (ke * c[k] - fr * sk - cvd2 * visc - md2 * (sc0 * om_rest)) * q0 -
                        q0md2 * (g[0] + g[1]);
      const double beta = (bm + md2 * (sc0 * e + k * p1) + cvd2 * p0) * q0;
      const double fk = gk - beta * w[k];
      om_last = e * w[k] + om_rest;
      of[k] = V2{om_last, fk};
      w[k + 1] = fk * inv[k + 1];
      wb[k + 1] = V2{w[k + 1], w[k + 1]};
      c[k + 1] = (v_[k] * il - r_l * c[k] - ke_l * w[k]) * inv[k + 1];
    }
    for (int k = 1; k <= P; ++k) {
      x_[kAlpha][k] = w[k - 1] * inv[k];
      x_[kOmega][k] = w[k];
      x_[kCurrent][k] = c[k];
    }
  }

  // Interior check points: a witness of the angle (dead centre, friction
  // breakpoint) is monotone within a half turn, but omega may graze 0 and
  // return within one step (at a stick onset), where the step's end shows
  // no sign change. Only if omega can reach 0 in the step at all, i.e.
  // |w_0| <= sum_{k>=1} |w_k| h^k, the points are h/8, ..., 7h/8 and the
  // extrema of omega between them (roots of omega' where it changes sign,
  // by bisection), sorted, in *out; returns their number.
  static constexpr int kMaxChecks = 16;
  int InteriorChecks(double h, double* out) const {
    const double* w = x_[kOmega];
    const int p = p_;
    if (std::fabs(w[0]) > Reach(h)) return 0;
    auto dw = [w, p](double tau) {  // omega'(tau)
      double s = p * w[p];
      for (int k = p - 1; k >= 1; --k) s = s * tau + k * w[k];
      return s;
    };
    int n = 0;
    double lo = 0.0, d_lo = dw(0.0);
    for (int i = 1; i <= 8; ++i) {
      const double hi = h * i / 8.0, d_hi = dw(hi);
      if ((d_lo < 0.0) != (d_hi < 0.0) && d_lo != 0.0 && d_hi != 0.0) {
        double a = lo, b = hi, fa = d_lo;
        for (int it = 0; it < 40; ++it) {
          const double m = 0.5 * (a + b), fm = dw(m);
          if ((fm < 0.0) == (fa < 0.0)) {
            a = m;
            fa = fm;
          } else {
            b = m;
          }
        }
        const double ext = 0.5 * (a + b);
        if (ext > 0.0 && ext < hi) out[n++] = ext;
      }
      if (i < 8) out[n++] = hi;
      lo = hi;
      d_lo = d_hi;
    }
    return n;
  }

  // The step of the header comment.
  double StepSize() const {
    const int p = p_;
    double n1 = 0.0, n2 = 0.0;
    for (int m = 0; m < kN; ++m) {
      const double itol = 1.0 / (scale_[m] * (atol_ + rtol_ * std::fabs(x_[m][0])));
      n1 = std::max(n1, std::fabs(x_[m][p - 1]) * itol);
      n2 = std::max(n2, std::fabs(x_[m][p]) * itol);
    }
    // min(n1^(-1/(p-1)), n2^(-1/p)) = 2^-max(log2 n1 / (p-1), log2 n2 / p)
    const double l = std::max(n1 > 0.0 ? taylor::RoughLog2(n1) * taylor::kReciprocals.v[p - 1] : -1e300,
                              n2 > 0.0 ? taylor::RoughLog2(n2) * taylor::kReciprocals.v[p] : -1e300);
    return std::min({max_step_, z_max_ / lambda_, taylor::RoughExp2(-l)});
  }

  // sum_{k>=1} |w_k| h^k: omega's largest possible change within h.
  double Reach(double h) const {
    switch (p_) {
      case 8: return ReachOrder<8>(h);
      case 12: return ReachOrder<12>(h);
      case 18: return ReachOrder<18>(h);
      case 20: return ReachOrder<20>(h);
      default: return ReachOrder<24>(h);
    }
  }
  template <int P>
  double ReachOrder(double h) const {
    const double* w = x_[kOmega];
    double reach = 0.0;
#pragma GCC unroll 32
    for (int k = P; k >= 1; --k) reach = (reach + std::fabs(w[k])) * h;
    return reach;
  }

  // y(t_old_ + tau) = sum_k y_k tau^k in Estrin's form: four Horner chains
  // in tau^4 (the coefficients k mod 4), joined by tau and tau^2; alpha and
  // omega in one vector, the current's chains pairwise in another. The
  // step's end starts the next expansion, so its latency counts (a single
  // Horner chain of p terms: docs/performance.md, "Cost of a step").
  void Eval(double tau, double* y) const {
    switch (p_) {
      case 8: EvalOrder<8>(tau, y); break;
      case 12: EvalOrder<12>(tau, y); break;
      case 18: EvalOrder<18>(tau, y); break;
      case 20: EvalOrder<20>(tau, y); break;
      default: EvalOrder<24>(tau, y); break;
    }
  }
  template <int P>
  void EvalOrder(double tau, double* y) const {
    const double t2 = tau * tau, t4 = t2 * t2;
    const double* a = x_[kAlpha];
    const double* w = x_[kOmega];
    const double* c = x_[kCurrent];
    auto aw = [a, w](int k) { return k <= P ? V2{a[k], w[k]} : V2{0.0, 0.0}; };
    auto cc = [c](int k0, int k1) { return V2{k0 <= P ? c[k0] : 0.0, k1 <= P ? c[k1] : 0.0}; };
    constexpr int kTop = P / 4;
    V2 q0 = aw(4 * kTop), q1 = aw(4 * kTop + 1), q2 = aw(4 * kTop + 2), q3 = aw(4 * kTop + 3);
    V2 c01 = cc(4 * kTop, 4 * kTop + 1), c23 = cc(4 * kTop + 2, 4 * kTop + 3);
#pragma GCC unroll 32
    for (int j = kTop - 1; j >= 0; --j) {
      q0 = q0 * t4 + aw(4 * j);
      q1 = q1 * t4 + aw(4 * j + 1);
      q2 = q2 * t4 + aw(4 * j + 2);
      q3 = q3 * t4 + aw(4 * j + 3);
      c01 = c01 * t4 + cc(4 * j, 4 * j + 1);
      c23 = c23 * t4 + cc(4 * j + 2, 4 * j + 3);
    }
    const V2 r = (q0 + q1 * tau) + (q2 + q3 * tau) * t2;
    const V2 rc = c01 + c23 * t2;
    y[kAlpha] = r[0];
    y[kOmega] = r[1];
    y[kCurrent] = rc[0] + rc[1] * tau;
  }

  const System* system_;
  const VoltageProfile* voltage_{nullptr};
  // Configuration (BeginRun).
  double rtol_{0.0}, atol_{0.0}, max_step_{kInf};
  double scale_[kN]{1.0, 1.0, 1.0};
  int p_{18};
  double z_max_{1.0}, lambda_{1.0};
  // sin, cos of the last expansions' angle and voltage phase.
  taylor::AngleSinCos angle_, phase_;
  // The last expansion: x_[m][k] = y_{m,k}; the voltage's coefficients.
  double x_[kN][kMaxOrder + 1]{};
  double v_[kMaxOrder + 1]{};
  double sine_factors_[kMaxOrder + 1]{};  // taylor::SineFactors(omega_v)
  // State of the integration.
  double t_{0.0}, t_old_{0.0}, t_stop_{kInf}, h_last_{0.0};
  double y_[kN]{}, y_old_[kN]{};
  GuardLocator guards_;
  int root_index_{-1};
  bool have_step_{false};
  long nst_{0}, nfe_{0}, nge_{0};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_TAYLOR_H_
