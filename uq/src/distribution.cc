#include "stickslip/uq/distribution.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include <boost/math/distributions/gamma.hpp>
#include <boost/math/distributions/normal.hpp>

#include "stickslip/format.h"

namespace stickslip::uq {

namespace {

const boost::math::normal_distribution<double> kStandardNormal(0.0, 1.0);

double Phi(double z) { return boost::math::cdf(kStandardNormal, z); }
double PhiComplement(double z) {
  return boost::math::cdf(boost::math::complement(kStandardNormal, z));
}

// The standard normal truncated to [a, b] at probability u. Above the mean
// the upper tail Q(z) = 1 - Phi(z) is interpolated instead of Phi, which
// would round to 1.
double TruncatedStandardNormalQuantile(double a, double b, double u) {
  if (a >= 0.0) {
    const double qa = PhiComplement(a), qb = PhiComplement(b);
    return boost::math::quantile(boost::math::complement(kStandardNormal, qa - u * (qa - qb)));
  }
  const double pa = Phi(a), pb = Phi(b);
  return boost::math::quantile(kStandardNormal, pa + u * (pb - pa));
}

// Probability mass of [a, b] under the standard normal, without cancellation.
double StandardNormalMass(double a, double b) {
  if (a >= 0.0) return PhiComplement(a) - PhiComplement(b);
  if (b <= 0.0) return Phi(b) - Phi(a);
  return 1.0 - Phi(a) - PhiComplement(b);
}

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

std::string KeyValue(const char* key, double value) {
  return std::string(key) + " = " + FormatNumber(value);
}

// u in [kSmallestU, kLargestU] by its bits: positive doubles are ordered as
// their bit patterns, so a bisection over the bits visits every double u.
std::uint64_t Bits(double u) {
  std::uint64_t b = 0;
  std::memcpy(&b, &u, sizeof b);
  return b;
}
double FromBits(std::uint64_t b) {
  double u = 0.0;
  std::memcpy(&u, &b, sizeof u);
  return u;
}

// The bits of the first u at which above(d.Quantile(u)) holds, for a
// predicate that holds from some u on (Quantile is monotone); one past
// kLargestU's if it never does.
template <class Above>
std::uint64_t FirstU(const Distribution& d, Above above) {
  std::uint64_t lo = Bits(kSmallestU), hi = Bits(kLargestU) + 1;
  while (lo < hi) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (above(d.Quantile(FromBits(mid)))) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

}  // namespace

const char* DistributionKindName(DistributionKind kind) {
  switch (kind) {
    case DistributionKind::kUniform: return "uniform";
    case DistributionKind::kNormal: return "normal";
    case DistributionKind::kLognormal: return "lognormal";
    case DistributionKind::kGamma: return "gamma";
    case DistributionKind::kTruncatedNormal: return "truncated_normal";
  }
  return "?";
}

bool ParseDistributionKind(const std::string& name, DistributionKind* kind) {
  for (DistributionKind k : {DistributionKind::kUniform, DistributionKind::kNormal,
                             DistributionKind::kLognormal, DistributionKind::kGamma,
                             DistributionKind::kTruncatedNormal}) {
    if (name == DistributionKindName(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

Distribution Distribution::Uniform(double lower, double upper) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.lower = lower;
  d.upper = upper;
  return d;
}

Distribution Distribution::Normal(double mean, double sd) {
  Distribution d;
  d.kind = DistributionKind::kNormal;
  d.mean = mean;
  d.sd = sd;
  return d;
}

Distribution Distribution::Lognormal(double median, double sigma_log) {
  Distribution d;
  d.kind = DistributionKind::kLognormal;
  d.median = median;
  d.sigma_log = sigma_log;
  return d;
}

Distribution Distribution::Gamma(double mean, double cv) {
  Distribution d;
  d.kind = DistributionKind::kGamma;
  d.mean = mean;
  d.cv = cv;
  return d;
}

Distribution Distribution::TruncatedNormal(double mean, double sd, double lower,
                                           double upper) {
  Distribution d = Normal(mean, sd);
  d.kind = DistributionKind::kTruncatedNormal;
  d.lower = lower;
  d.upper = upper;
  return d;
}

bool Distribution::IsValid(std::string* error) const {
  auto finite = [&](const char* key, double v) {
    return std::isfinite(v) || Fail(error, KeyValue(key, v) + ": must be finite");
  };
  auto positive = [&](const char* key, double v) {
    return (finite(key, v) && v > 0.0) || Fail(error, KeyValue(key, v) + ": must be > 0");
  };
  auto interval = [&]() {
    return (finite("lower", lower) && finite("upper", upper) && lower < upper) ||
           Fail(error, KeyValue("lower", lower) + " >= " + KeyValue("upper", upper) +
                           ": lower must be < upper");
  };
  switch (kind) {
    case DistributionKind::kUniform:
      return interval();
    case DistributionKind::kNormal:
      return finite("mean", mean) && positive("sd", sd);
    case DistributionKind::kLognormal:
      return positive("median", median) && positive("sigma_log", sigma_log);
    case DistributionKind::kGamma:
      return positive("mean", mean) && positive("cv", cv);
    case DistributionKind::kTruncatedNormal: {
      if (!finite("mean", mean) || !positive("sd", sd) || !interval()) return false;
      const double mass = StandardNormalMass((lower - mean) / sd, (upper - mean) / sd);
      return std::isnormal(mass) ||
             Fail(error, KeyValue("lower", lower) + ", " + KeyValue("upper", upper) +
                             ": the interval has no probability mass under normal(" +
                             KeyValue("mean", mean) + ", " + KeyValue("sd", sd) + ")");
    }
  }
  return Fail(error, "unknown distribution kind");
}

double Distribution::Quantile(double u) const {
  switch (kind) {
    case DistributionKind::kUniform:
      return lower + u * (upper - lower);
    case DistributionKind::kNormal:
      return mean + sd * boost::math::quantile(kStandardNormal, u);
    case DistributionKind::kLognormal:
      return median * std::exp(sigma_log * boost::math::quantile(kStandardNormal, u));
    case DistributionKind::kGamma: {
      const double shape = 1.0 / (cv * cv), scale = mean * cv * cv;
      return boost::math::quantile(boost::math::gamma_distribution<double>(shape, scale), u);
    }
    case DistributionKind::kTruncatedNormal: {
      const double x = mean + sd * TruncatedStandardNormalQuantile((lower - mean) / sd,
                                                                   (upper - mean) / sd, u);
      return std::fmin(std::fmax(x, lower), upper);  // rounding stays inside
    }
  }
  return std::nan("");
}

double Distribution::LargestNegativeDraw() const {
  const std::uint64_t k = FirstU(*this, [](double x) { return x >= 0.0; });
  return k == Bits(kSmallestU) ? std::nan("") : Quantile(FromBits(k - 1));
}

double Distribution::SmallestPositiveDraw() const {
  const std::uint64_t k = FirstU(*this, [](double x) { return x > 0.0; });
  return k > Bits(kLargestU) ? std::nan("") : Quantile(FromBits(k));
}

std::string Distribution::Describe() const {
  std::string s = DistributionKindName(kind);
  switch (kind) {
    case DistributionKind::kUniform:
      return s + "(lower " + FormatNumber(lower) + ", upper " + FormatNumber(upper) + ")";
    case DistributionKind::kNormal:
      return s + "(mean " + FormatNumber(mean) + ", sd " + FormatNumber(sd) + ")";
    case DistributionKind::kLognormal:
      return s + "(median " + FormatNumber(median) + ", sigma_log " + FormatNumber(sigma_log) +
             ")";
    case DistributionKind::kGamma:
      return s + "(mean " + FormatNumber(mean) + ", cv " + FormatNumber(cv) + ")";
    case DistributionKind::kTruncatedNormal:
      return s + "(mean " + FormatNumber(mean) + ", sd " + FormatNumber(sd) + ", lower " +
             FormatNumber(lower) + ", upper " + FormatNumber(upper) + ")";
  }
  return s;
}

}  // namespace stickslip::uq
