#include "stickslip/voltage.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "fast_trig.h"
#include "stickslip/format.h"

namespace stickslip {

VoltageProfile VoltageProfile::Constant(double v) {
  VoltageProfile p;
  p.kind = VoltageKind::kConstant;
  p.v0 = v;
  p.v1 = 0.0;
  return p;
}

VoltageProfile VoltageProfile::Sine(double v0, double v1, double omega_v) {
  VoltageProfile p;
  p.kind = VoltageKind::kSine;
  p.v0 = v0;
  p.v1 = v1;
  p.omega_v = omega_v;
  return p;
}

VoltageProfile VoltageProfile::Fourier(double v0, double omega_v,
                                       std::vector<double> a,
                                       std::vector<double> b) {
  VoltageProfile p;
  p.kind = VoltageKind::kFourier;
  p.v0 = v0;
  p.v1 = 0.0;
  p.omega_v = omega_v;
  p.a = std::move(a);
  p.b = std::move(b);
  return p;
}

VoltageProfile VoltageProfile::PiecewiseLinear(std::vector<double> times,
                                               std::vector<double> values,
                                               bool periodic) {
  VoltageProfile p;
  p.kind = VoltageKind::kPiecewiseLinear;
  p.v0 = 0.0;
  p.v1 = 0.0;
  p.times = std::move(times);
  p.values = std::move(values);
  p.periodic = periodic;
  return p;
}

namespace {
// Maps t into the table's range for a periodic table.
double Wrap(const VoltageProfile& p, double t) {
  const double t0 = p.times.front();
  const double period = p.times.back() - t0;
  double tau = std::fmod(t - t0, period);
  if (tau < 0.0) tau += period;
  return t0 + tau;
}

// Index i of the segment [times[i], times[i+1]] holding tau (right-continuous).
size_t Segment(const std::vector<double>& times, double tau) {
  auto it = std::upper_bound(times.begin(), times.end(), tau);
  size_t i = static_cast<size_t>(it - times.begin());
  if (i == 0) return 0;
  if (i >= times.size()) return times.size() - 2;
  return i - 1;
}
}  // namespace

double VoltageProfile::operator()(double t) const {
  switch (kind) {
    case VoltageKind::kConstant:
      return v0;
    case VoltageKind::kSine:
      return v0 + v1 * internal::Sin(omega_v * t);
    case VoltageKind::kFourier: {
      double c1, s1;
      internal::SinCos(omega_v * t, &s1, &c1);
      double ck = c1, sk = s1, v = v0;
      const size_t n = std::max(a.size(), b.size());
      for (size_t k = 0; k < n; ++k) {
        if (k < a.size()) v += a[k] * ck;
        if (k < b.size()) v += b[k] * sk;
        const double cn = ck * c1 - sk * s1;  // angle addition: (k+2) omega t
        sk = sk * c1 + ck * s1;
        ck = cn;
      }
      return v;
    }
    case VoltageKind::kPiecewiseLinear: {
      if (times.size() == 1) return values.front();
      double tau = periodic ? Wrap(*this, t) : t;
      if (tau <= times.front()) return values.front();
      if (tau >= times.back()) return values.back();
      const size_t i = Segment(times, tau);
      const double w = (tau - times[i]) / (times[i + 1] - times[i]);
      return values[i] + w * (values[i + 1] - values[i]);
    }
  }
  return 0.0;
}

double VoltageProfile::Derivative(double t) const {
  switch (kind) {
    case VoltageKind::kConstant:
      return 0.0;
    case VoltageKind::kSine:
      return v1 * omega_v * std::cos(omega_v * t);
    case VoltageKind::kFourier: {
      double dv = 0.0;
      const size_t n = std::max(a.size(), b.size());
      for (size_t k = 0; k < n; ++k) {
        const double w = (k + 1) * omega_v;
        if (k < a.size()) dv -= a[k] * w * std::sin(w * t);
        if (k < b.size()) dv += b[k] * w * std::cos(w * t);
      }
      return dv;
    }
    case VoltageKind::kPiecewiseLinear: {
      if (times.size() == 1) return 0.0;
      double tau = periodic ? Wrap(*this, t) : t;
      if (!periodic && (tau < times.front() || tau >= times.back())) return 0.0;
      const size_t i = Segment(times, tau);
      return (values[i + 1] - values[i]) / (times[i + 1] - times[i]);
    }
  }
  return 0.0;
}

std::vector<double> VoltageProfile::Kinks(double t0, double t1) const {
  std::vector<double> out;
  if (kind != VoltageKind::kPiecewiseLinear || times.size() < 2) return out;
  if (!periodic) {
    for (double k : times)
      if (k > t0 && k <= t1) out.push_back(k);
    return out;
  }
  const double period = times.back() - times.front();
  // First period index whose knots may lie after t0.
  double n = std::floor((t0 - times.front()) / period);
  for (;; n += 1.0) {
    const double base = n * period;
    if (times.front() + base > t1) break;
    for (size_t i = 0; i + 1 < times.size(); ++i) {  // back() == next front()
      const double k = times[i] + base;
      if (k > t0 && k <= t1) out.push_back(k);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

const char* VoltageProfile::KindName() const {
  switch (kind) {
    case VoltageKind::kConstant: return "constant";
    case VoltageKind::kSine: return "sine";
    case VoltageKind::kFourier: return "fourier";
    case VoltageKind::kPiecewiseLinear: return "piecewise_linear";
  }
  return "?";
}

bool VoltageProfile::IsValid(std::string* error) const {
  std::ostringstream os;
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  auto finite = [&](const char* name, double v) {
    if (std::isfinite(v)) return true;
    os << name << " = " << FormatNumber(v) << ": must be a finite number";
    return false;
  };
  switch (kind) {
    case VoltageKind::kConstant:
      if (!finite("v0", v0)) return fail(os.str());
      return true;
    case VoltageKind::kSine:
      if (!finite("v0", v0) || !finite("v1", v1) || !finite("omega_v", omega_v))
        return fail(os.str());
      if (omega_v < 0.0) {
        os << "omega_v = " << FormatNumber(omega_v) << ": must be >= 0 [rad/s]";
        return fail(os.str());
      }
      return true;
    case VoltageKind::kFourier:
      if (!finite("v0", v0) || !finite("omega_v", omega_v)) return fail(os.str());
      if (!(omega_v > 0.0)) {
        os << "omega_v = " << FormatNumber(omega_v) << ": must be > 0 [rad/s]";
        return fail(os.str());
      }
      for (size_t k = 0; k < a.size(); ++k)
        if (!std::isfinite(a[k])) {
          os << "a[" << k << "] = " << FormatNumber(a[k]) << ": must be a finite number";
          return fail(os.str());
        }
      for (size_t k = 0; k < b.size(); ++k)
        if (!std::isfinite(b[k])) {
          os << "b[" << k << "] = " << FormatNumber(b[k]) << ": must be a finite number";
          return fail(os.str());
        }
      return true;
    case VoltageKind::kPiecewiseLinear:
      if (times.empty()) return fail("times: piecewise-linear voltage needs at least one knot");
      if (times.size() != values.size()) {
        os << "times/values: sizes differ (" << times.size() << " vs "
           << values.size() << ")";
        return fail(os.str());
      }
      for (size_t i = 0; i < times.size(); ++i) {
        if (!std::isfinite(times[i])) {
          os << "times[" << i << "] = " << FormatNumber(times[i]) << ": must be a finite number";
          return fail(os.str());
        }
        if (!std::isfinite(values[i])) {
          os << "values[" << i << "] = " << FormatNumber(values[i]) << ": must be a finite number";
          return fail(os.str());
        }
        if (i > 0 && !(times[i] > times[i - 1])) {
          os << "times[" << i << "] = " << FormatNumber(times[i])
             << ": knot times must be strictly increasing (previous "
             << FormatNumber(times[i - 1]) << ")";
          return fail(os.str());
        }
      }
      if (periodic && times.size() < 2)
        return fail("times: a periodic piecewise-linear voltage needs at least two knots");
      return true;
  }
  return fail("voltage: unknown kind");
}

bool VoltageProfile::Get(const std::string& name, double* value) const {
  if (kind == VoltageKind::kPiecewiseLinear) return false;
  if (name == "v0") { *value = v0; return true; }
  if (name == "v1" && kind == VoltageKind::kSine) { *value = v1; return true; }
  if (name == "omega_v" && kind != VoltageKind::kConstant) { *value = omega_v; return true; }
  if (kind == VoltageKind::kFourier && name.size() > 1 &&
      (name[0] == 'a' || name[0] == 'b')) {
    const std::vector<double>& coeffs = name[0] == 'a' ? a : b;
    char* end = nullptr;
    const long k = std::strtol(name.c_str() + 1, &end, 10);
    if (*end != '\0' || k < 1 || static_cast<size_t>(k) > coeffs.size()) return false;
    *value = coeffs[k - 1];
    return true;
  }
  return false;
}

bool VoltageProfile::Set(const std::string& name, double value) {
  double current = 0.0;
  if (!Get(name, &current)) return false;
  if (name == "v0") v0 = value;
  else if (name == "v1") v1 = value;
  else if (name == "omega_v") omega_v = value;
  else (name[0] == 'a' ? a : b)[std::strtol(name.c_str() + 1, nullptr, 10) - 1] = value;
  return true;
}

VoltageProfile TimeShifted(const VoltageProfile& v, double t0) {
  if (t0 == 0.0) return v;
  VoltageProfile s = v;
  switch (v.kind) {
    case VoltageKind::kConstant:
      return s;
    case VoltageKind::kSine: {
      // v0 + v1 sin(w (t + t0)) = v0 + v1 sin(w t0) cos(w t) + v1 cos(w t0) sin(w t)
      const double ph = v.omega_v * t0;
      return VoltageProfile::Fourier(v.v0, v.omega_v, {v.v1 * std::sin(ph)},
                                     {v.v1 * std::cos(ph)});
    }
    case VoltageKind::kFourier: {
      // a cos(k w (t + t0)) + b sin(k w (t + t0)) with phase k w t0.
      for (size_t k = 0; k < std::max(v.a.size(), v.b.size()); ++k) {
        const double ph = static_cast<double>(k + 1) * v.omega_v * t0;
        const double a = k < v.a.size() ? v.a[k] : 0.0, b = k < v.b.size() ? v.b[k] : 0.0;
        if (s.a.size() <= k) s.a.resize(k + 1, 0.0);
        if (s.b.size() <= k) s.b.resize(k + 1, 0.0);
        s.a[k] = a * std::cos(ph) + b * std::sin(ph);
        s.b[k] = b * std::cos(ph) - a * std::sin(ph);
      }
      return s;
    }
    case VoltageKind::kPiecewiseLinear:
      for (double& x : s.times) x -= t0;
      return s;
  }
  return s;
}

}  // namespace stickslip
