#include "stickslip/optimize/budget.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "format.h"

namespace stickslip::optimize {

using internal::kTwoPi;

namespace {

// Period of the highest harmonic of a smooth profile [s]; 0 for a constant.
double ShortestPeriod(const VoltageProfile& v) {
  switch (v.kind) {
    case VoltageKind::kSine:
      return v.v1 != 0.0 && v.omega_v != 0.0 ? kTwoPi / std::fabs(v.omega_v) : 0.0;
    case VoltageKind::kFourier: {
      const size_t k = std::max(v.a.size(), v.b.size());
      return k > 0 && v.omega_v != 0.0
                 ? kTwoPi / (std::fabs(v.omega_v) * static_cast<double>(k))
                 : 0.0;
    }
    default:
      return 0.0;
  }
}

// Golden-section search for the maximum of |v| on [a, b].
double RefineMax(const VoltageProfile& v, double a, double b) {
  const double r = 0.6180339887498949;
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = std::fabs(v(c)), fd = std::fabs(v(d));
  double best = std::max({std::fabs(v(a)), std::fabs(v(b)), fc, fd});
  while (b - a > 1e-13) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = std::fabs(v(c));
      best = std::max(best, fc);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = std::fabs(v(d));
      best = std::max(best, fd);
    }
  }
  return best;
}

}  // namespace

bool SupplyBudget::HasAny() const {
  return std::isfinite(v_peak) || std::isfinite(v_rms) || std::isfinite(p_mean);
}

bool SupplyBudget::IsValid(std::string* error) const {
  auto check = [&](const char* name, double x, const char* unit) {
    if (std::isnan(x) || !(x > 0.0)) {
      if (error) *error = std::string(name) + " = " + FormatNumber(x) + ": must be > 0 [" + unit + "]";
      return false;
    }
    return true;
  };
  return check("v_peak", v_peak, "V") && check("v_rms", v_rms, "V") &&
         check("p_mean", p_mean, "W");
}

VoltageMeasures MeasureVoltage(const VoltageProfile& v, double t_a) {
  VoltageMeasures m;
  if (!(t_a > 0.0)) return m;
  if (v.kind == VoltageKind::kPiecewiseLinear) {
    // Breakpoints: 0, every kink inside (0, t_a), t_a. Linear in between.
    std::vector<double> t = {0.0};
    for (double k : v.Kinks(0.0, t_a))
      if (k < t_a) t.push_back(k);
    t.push_back(t_a);
    double integral = 0.0;
    double va = v(t[0]);
    m.peak = std::fabs(va);
    for (size_t i = 1; i < t.size(); ++i) {
      const double h = t[i] - t[i - 1];
      // Value at the right end of the segment, approached from the left:
      // the interpolant is continuous, so v(t[i]) is it.
      const double vb = v(t[i]);
      integral += h * (va * va + va * vb + vb * vb) / 3.0;
      m.peak = std::max(m.peak, std::fabs(vb));
      va = vb;
    }
    m.rms = std::sqrt(std::max(integral, 0.0) / t_a);
    return m;
  }
  const double period = ShortestPeriod(v);
  if (period == 0.0) {  // constant (or a sine with no amplitude)
    m.peak = std::fabs(v(0.0));
    m.rms = m.peak;
    return m;
  }
  // RMS: 5-point Gauss-Legendre on panels of at most period / 16.
  static const double kX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                               0.5384693101056831, 0.9061798459386640};
  static const double kW[5] = {0.2369268850561891, 0.4786286704993665,
                               0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  const long panels = std::max(1L, static_cast<long>(std::ceil(t_a / (period / 16.0))));
  const double h = t_a / static_cast<double>(panels);
  double integral = 0.0;
  for (long p = 0; p < panels; ++p) {
    const double mid = (static_cast<double>(p) + 0.5) * h;
    for (int q = 0; q < 5; ++q) {
      const double y = v(mid + 0.5 * h * kX[q]);
      integral += 0.5 * h * kW[q] * y * y;
    }
  }
  m.rms = std::sqrt(integral / t_a);
  // Peak: grid of 64 points per shortest period, each local maximum of |v|
  // (and the ends) refined.
  const long n = std::max(4L, static_cast<long>(std::ceil(t_a / (period / 64.0))));
  const double dt = t_a / static_cast<double>(n);
  std::vector<double> y(static_cast<size_t>(n) + 1);
  for (long i = 0; i <= n; ++i) y[i] = std::fabs(v(static_cast<double>(i) * dt));
  m.peak = std::max(y.front(), y.back());
  for (long i = 0; i <= n; ++i) {
    const double left = i > 0 ? y[i - 1] : -1.0;
    const double right = i < n ? y[i + 1] : -1.0;
    if (y[i] >= left && y[i] >= right) {
      const double a = std::max(0.0, (static_cast<double>(i) - 1.0) * dt);
      const double b = std::min(t_a, (static_cast<double>(i) + 1.0) * dt);
      m.peak = std::max(m.peak, RefineMax(v, a, b));
    }
  }
  return m;
}

void CheckBudget(const SupplyBudget& budget, ConstraintValues* c) {
  double worst = -std::numeric_limits<double>::infinity();
  auto ratio = [&](double value, double limit) {
    if (std::isfinite(limit)) worst = std::max(worst, value / limit - 1.0);
  };
  ratio(c->peak, budget.v_peak);
  ratio(c->rms, budget.v_rms);
  if (std::isfinite(budget.p_mean)) {
    if (std::isnan(c->power)) {
      worst = std::max(worst, std::numeric_limits<double>::infinity());
    } else {
      ratio(c->power, budget.p_mean);
    }
  }
  if (!std::isfinite(worst) && worst < 0.0) worst = -1.0;  // no limits at all
  c->violation = worst;
  c->feasible = worst <= 1e-12;
}

}  // namespace stickslip::optimize
