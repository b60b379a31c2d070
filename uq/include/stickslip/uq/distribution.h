// stickslip/uq/distribution.h — the input distributions of an ensemble,
// sampled by the inverse of their cumulative distribution function.
//
// A draw is Quantile(u) for a u in (0, 1) from a random or quasi-random
// stream (random_stream.h, qmc.h), so the same u gives the same value on
// every platform and a low-discrepancy u gives low-discrepancy values. The
// quantile functions are Boost.Math's (boost/math/distributions), which are
// accurate to a few ulp far into the tails; the truncated normal is the
// normal's quantile of the rescaled u, taken on the side of the mean where it
// does not cancel.
//
//   uniform(lower, upper)               lower + u (upper - lower)
//   normal(mean, sd)                    mean + sd Phi^-1(u)
//   lognormal(median, sigma_log)        median exp(sigma_log Phi^-1(u)):
//                                       ln X ~ normal(ln median, sigma_log)
//   gamma(mean, cv)                     shape k = 1/cv^2, scale = mean cv^2:
//                                       mean and coefficient of variation
//                                       sd/mean = cv
//   truncated_normal(mean, sd, lower, upper)
//                                       normal(mean, sd) conditioned on
//                                       [lower, upper]
#ifndef STICKSLIP_UQ_DISTRIBUTION_H_
#define STICKSLIP_UQ_DISTRIBUTION_H_

#include <string>

namespace stickslip::uq {

enum class DistributionKind { kUniform, kNormal, kLognormal, kGamma, kTruncatedNormal };
// "uniform", "normal", "lognormal", "gamma", "truncated_normal".
const char* DistributionKindName(DistributionKind kind);
bool ParseDistributionKind(const std::string& name, DistributionKind* kind);

// The smallest and largest u any stream of this library produces: uniforms
// are (k + 1/2) 2^-52 for k = 0 .. 2^52 - 1 (the largest 53-bit double below
// 1 is 1 - 2^-53). Quantile is monotone, so Quantile(kSmallestU) ..
// Quantile(kLargestU) is the range of every draw.
constexpr double kSmallestU = 0x1.0p-53;
constexpr double kLargestU = 1.0 - 0x1.0p-53;

// One distribution; only the fields of its kind are used (see the table
// above), the others keep their defaults.
struct Distribution {
  DistributionKind kind{DistributionKind::kUniform};
  double lower{0.0}, upper{1.0};  // uniform, truncated_normal: the interval
  double mean{0.0}, sd{1.0};      // normal, truncated_normal; gamma: mean
  double median{1.0}, sigma_log{1.0};  // lognormal
  double cv{1.0};                 // gamma: sd / mean, > 0

  static Distribution Uniform(double lower, double upper);
  static Distribution Normal(double mean, double sd);
  static Distribution Lognormal(double median, double sigma_log);
  static Distribution Gamma(double mean, double cv);
  static Distribution TruncatedNormal(double mean, double sd, double lower, double upper);

  // Finite parameters; lower < upper; sd, sigma_log, median, cv > 0; gamma's
  // mean > 0; a truncated normal's interval with a probability mass that is
  // a normal double. Else writes "<key> = <value>: <reason>" (key as in the
  // table above) to *error.
  bool IsValid(std::string* error) const;
  // The value at probability u in (0, 1); valid distributions only.
  double Quantile(double u) const;
  // The draws nearest 0 on either side: the largest negative and the
  // smallest positive Quantile(u) over every double u in [kSmallestU,
  // kLargestU] (which holds every stream's u), NaN if no u draws a value of
  // that sign. With Quantile(kSmallestU) and Quantile(kLargestU) they bound
  // the magnitude of every draw (Quantile is monotone); found by bisection
  // over u. Valid distributions only.
  double LargestNegativeDraw() const;
  double SmallestPositiveDraw() const;
  // "lognormal(median 1, sigma_log 0.1)", for messages.
  std::string Describe() const;
};

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_DISTRIBUTION_H_
