#include "stickslip/optimize/profile_family.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "format.h"

namespace stickslip::optimize {

using internal::kTwoPi;

const char* FamilyKindName(FamilyKind kind) {
  switch (kind) {
    case FamilyKind::kSine: return "sine";
    case FamilyKind::kFourier: return "fourier";
    case FamilyKind::kPiecewiseLinear: return "piecewise_linear";
  }
  return "?";
}

bool ParseFamilyKind(const std::string& name, FamilyKind* kind) {
  for (FamilyKind k : {FamilyKind::kSine, FamilyKind::kFourier,
                       FamilyKind::kPiecewiseLinear}) {
    if (name == FamilyKindName(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

ProfileFamily ProfileFamily::Default(FamilyKind kind, double v_max, int size) {
  ProfileFamily f;
  f.kind = kind;
  if (kind == FamilyKind::kFourier && size > 0) f.harmonics = size;
  if (kind == FamilyKind::kPiecewiseLinear && size > 0) f.knots = size;
  for (const std::string& name : f.Names()) {
    double lo = 0.0, hi = v_max;
    if (name == "omega_v") {
      lo = 1.0;
      hi = 100.0;
    } else if (name == "period") {
      lo = kTwoPi / 100.0;
      hi = kTwoPi;
    } else if (kind == FamilyKind::kFourier && name != "v0") {
      lo = -v_max / 2.0;
      hi = v_max / 2.0;
    }
    f.lower.push_back(lo);
    f.upper.push_back(hi);
  }
  return f;
}

std::vector<std::string> ProfileFamily::Names() const {
  std::vector<std::string> n;
  switch (kind) {
    case FamilyKind::kSine:
      n = {"v0", "v1", "omega_v"};
      break;
    case FamilyKind::kFourier:
      n = {"v0", "omega_v"};
      for (int k = 1; k <= harmonics; ++k) n.push_back("a" + std::to_string(k));
      for (int k = 1; k <= harmonics; ++k) n.push_back("b" + std::to_string(k));
      break;
    case FamilyKind::kPiecewiseLinear:
      n = {"period"};
      for (int i = 0; i < knots; ++i) n.push_back("knot" + std::to_string(i));
      break;
  }
  return n;
}

size_t ProfileFamily::size() const {
  switch (kind) {
    case FamilyKind::kSine: return 3;
    case FamilyKind::kFourier: return 2 + 2 * static_cast<size_t>(std::max(harmonics, 0));
    case FamilyKind::kPiecewiseLinear: return 1 + static_cast<size_t>(std::max(knots, 0));
  }
  return 0;
}

std::vector<bool> ProfileFamily::VoltageParameters() const {
  std::vector<bool> v;
  for (const std::string& name : Names()) {
    v.push_back(name != "omega_v" && name != "period");
  }
  return v;
}

int ProfileFamily::IndexOf(const std::string& name) const {
  const std::vector<std::string> n = Names();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == name) return static_cast<int>(i);
  return -1;
}

VoltageProfile ProfileFamily::ToProfile(const std::vector<double>& p) const {
  if (p.size() != size()) {
    throw std::logic_error("ProfileFamily::ToProfile: " + std::to_string(p.size()) +
                           " parameters for a family of " + std::to_string(size()));
  }
  switch (kind) {
    case FamilyKind::kSine:
      return VoltageProfile::Sine(p[0], p[1], p[2]);
    case FamilyKind::kFourier: {
      const size_t k = static_cast<size_t>(harmonics);
      std::vector<double> a(p.begin() + 2, p.begin() + 2 + k);
      std::vector<double> b(p.begin() + 2 + k, p.end());
      return VoltageProfile::Fourier(p[0], p[1], std::move(a), std::move(b));
    }
    case FamilyKind::kPiecewiseLinear: {
      const double period = p[0];
      std::vector<double> times, values;
      for (int i = 0; i <= knots; ++i) {
        times.push_back(period * i / knots);
        values.push_back(p[1 + (i % knots)]);
      }
      return VoltageProfile::PiecewiseLinear(std::move(times), std::move(values),
                                             /*periodic=*/true);
    }
  }
  throw std::logic_error("ProfileFamily::ToProfile: unknown kind");
}

bool ProfileFamily::ParametersOf(const VoltageProfile& v,
                                 std::vector<double>* p) const {
  if (kind == FamilyKind::kSine && v.kind == VoltageKind::kSine) {
    *p = {v.v0, v.v1, v.omega_v};
    return true;
  }
  if (kind == FamilyKind::kFourier &&
      (v.kind == VoltageKind::kSine || v.kind == VoltageKind::kFourier)) {
    p->assign(size(), 0.0);
    (*p)[0] = v.v0;
    (*p)[1] = v.omega_v;
    const size_t k = static_cast<size_t>(harmonics);
    if (v.kind == VoltageKind::kSine) {
      (*p)[2 + k] = v.v1;  // b1
      return true;
    }
    if (v.a.size() > k || v.b.size() > k) return false;
    for (size_t i = 0; i < v.a.size(); ++i) (*p)[2 + i] = v.a[i];
    for (size_t i = 0; i < v.b.size(); ++i) (*p)[2 + k + i] = v.b[i];
    return true;
  }
  return false;
}

bool ProfileFamily::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (kind == FamilyKind::kFourier && (harmonics < 1 || harmonics > 50))
    return fail("harmonics = " + std::to_string(harmonics) + ": must be in 1..50");
  if (kind == FamilyKind::kPiecewiseLinear && (knots < 2 || knots > 200))
    return fail("knots = " + std::to_string(knots) + ": must be in 2..200");
  const std::vector<std::string> names = Names();
  if (lower.size() != names.size() || upper.size() != names.size())
    return fail("bounds: " + std::to_string(lower.size()) + " lower and " +
                std::to_string(upper.size()) + " upper values for " +
                std::to_string(names.size()) + " parameters");
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string range =
        "[" + FormatNumber(lower[i]) + ", " + FormatNumber(upper[i]) + "]";
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]))
      return fail("bounds of " + names[i] + " = " + range + ": must be finite");
    if (lower[i] > upper[i])
      return fail("bounds of " + names[i] + " = " + range + ": lower bound " +
                  FormatNumber(lower[i]) + " > upper bound " + FormatNumber(upper[i]));
    if ((names[i] == "omega_v" || names[i] == "period") && !(lower[i] > 0.0))
      return fail("bounds of " + names[i] + " = " + range + ": must be > 0");
  }
  return true;
}

}  // namespace stickslip::optimize
