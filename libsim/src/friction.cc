// FrictionField (stickslip/friction.h): segment lookup and validation.
#include "stickslip/friction.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "stickslip/format.h"

namespace stickslip {

int FrictionField::Segment(double x_cart, double heading) const {
  const auto below = heading > 0 ? std::upper_bound(x.begin(), x.end(), x_cart)
                                 : std::lower_bound(x.begin(), x.end(), x_cart);
  return static_cast<int>(below - x.begin());
}

namespace {

// "friction_field.<member>[i] = value: <reason>".
std::string Problem(const char* member, size_t i, double value, const std::string& reason) {
  return std::string("friction_field.") + member + "[" + std::to_string(i) + "] = " +
         FormatNumber(value) + ": " + reason;
}

bool ValidCoefficients(const char* member, const std::vector<double>& v, size_t count,
                       std::string* error) {
  if (v.size() != count) {
    *error = std::string("friction_field.") + member + " has " + std::to_string(v.size()) +
             (v.size() == 1 ? " value" : " values") + ": must have " + std::to_string(count) +
             " (one per segment: the breakpoints + 1)";
    return false;
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) {
      *error = Problem(member, i, v[i], "must be a finite number >= 0");
      return false;
    }
  }
  return true;
}

}  // namespace

bool FrictionField::IsValid(double d, std::string* error) const {
  std::string e;
  if (!active()) {
    if (x.empty() && mu_static.empty()) return true;
    e = "friction_field.mu is empty: a field with breakpoints or static values needs its "
        "kinetic values";
  } else {
    for (size_t i = 0; i < x.size() && e.empty(); ++i) {
      if (!std::isfinite(x[i]) || !(x[i] > -d && x[i] < d))
        e = Problem("x", i, x[i], "must be inside (-d, d) = (" + FormatNumber(-d) + ", " +
                                      FormatNumber(d) + ") [m]");
      else if (i > 0 && !(x[i] > x[i - 1]))
        e = Problem("x", i, x[i], "breakpoints must be strictly increasing (previous " +
                                      FormatNumber(x[i - 1]) + ")");
    }
    if (e.empty()) ValidCoefficients("mu", mu, x.size() + 1, &e);
    if (e.empty() && !mu_static.empty())
      ValidCoefficients("mu_static", mu_static, x.size() + 1, &e);
  }
  if (e.empty()) return true;
  if (error) *error = e;
  return false;
}

}  // namespace stickslip
