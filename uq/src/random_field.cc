#include "stickslip/uq/random_field.h"

#include <cmath>

#include "stickslip/format.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {

namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// A coefficient's distribution: valid, every draw finite and >= 0.
bool CheckCoefficient(const char* key, const Distribution& d, std::string* error) {
  std::string why;
  if (!d.IsValid(&why)) return Fail(error, std::string(key) + "." + why);
  const double lo = d.Quantile(kSmallestU), hi = d.Quantile(kLargestU);
  if (!(lo >= 0.0) || !std::isfinite(hi)) {
    return Fail(error, std::string(key) + ": " + d.Describe() + " draws values down to " +
                           FormatNumber(lo) + " and up to " + FormatNumber(hi) +
                           ": a friction coefficient must be finite and >= 0");
  }
  return true;
}

}  // namespace

bool RandomFrictionField::IsValid(double d_min, std::string* error) const {
  if (!(rate >= 0.0) || !std::isfinite(rate)) {
    return Fail(error, "rate = " + FormatNumber(rate) +
                           ": must be a finite number >= 0 (breakpoints per metre)");
  }
  const double lo = std::isnan(from) ? -d_min : from, hi = std::isnan(to) ? d_min : to;
  if (!(lo < hi) || lo < -d_min || hi > d_min) {
    return Fail(error, "x_range = [" + FormatNumber(lo) + ", " + FormatNumber(hi) +
                           "]: must be an interval inside the rail [-d, d] = [" +
                           FormatNumber(-d_min) + ", " + FormatNumber(d_min) + "] [m]");
  }
  if (rate * (hi - lo) > kMaxExpectedBreakpoints) {
    return Fail(error, "rate = " + FormatNumber(rate) + ": " + FormatNumber(rate * (hi - lo)) +
                           " breakpoints expected on the span, more than " +
                           FormatNumber(kMaxExpectedBreakpoints));
  }
  if (!CheckCoefficient("mu", mu, error)) return false;
  return !has_mu_static || CheckCoefficient("mu_static", mu_static, error);
}

FrictionField RandomFrictionField::Draw(std::uint64_t seed, std::uint64_t index,
                                        double d) const {
  FrictionField f;
  const double lo = std::isnan(from) ? -d : from, hi = std::isnan(to) ? d : to;
  if (rate > 0.0) {
    CounterStream gaps(seed, index, kFieldBreakpointStream);
    double x = lo;
    for (;;) {
      x += -std::log(gaps.NextUniform()) / rate;
      if (!(x < hi)) break;
      // Strictly inside (lo, hi) and increasing: libsim's field contract.
      if (x > lo && (f.x.empty() || x > f.x.back())) f.x.push_back(x);
    }
  }
  CounterStream values(seed, index, kFieldValueStream);
  for (size_t j = 0; j <= f.x.size(); ++j) {
    f.mu.push_back(mu.Quantile(values.NextUniform()));
    const double u_static = values.NextUniform();
    if (has_mu_static) f.mu_static.push_back(mu_static.Quantile(u_static));
  }
  return f;
}

double MeanKinetic(const FrictionField& field, double d) {
  double sum = 0.0, left = -d;
  for (int k = 0; k < field.segments(); ++k) {
    const double right = k < static_cast<int>(field.x.size()) ? field.x[static_cast<size_t>(k)] : d;
    sum += field.Kinetic(k) * (right - left);
    left = right;
  }
  return sum / (2.0 * d);
}

}  // namespace stickslip::uq
