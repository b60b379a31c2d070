#include "stickslip/uq/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace stickslip::uq {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Order-preserving map of doubles to unsigned integers: negative numbers
// have every bit flipped, the others only the sign bit.
std::uint64_t OrderedKey(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits >> 63) != 0 ? ~bits : bits | (std::uint64_t{1} << 63);
}

double FromOrderedKey(std::uint64_t key) {
  const std::uint64_t bits = (key >> 63) != 0 ? key & ~(std::uint64_t{1} << 63) : ~key;
  double x = 0.0;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// The order statistics x_(rank) for every rank in `ranks` (each in [0, n)):
// eight passes of 8-bit radix selection.
std::map<long, double> OrderStatistics(const ColumnReplay& replay, const std::vector<long>& ranks) {
  struct Target {
    long rank{0};  // rank among the values sharing `prefix`
    std::uint64_t prefix{0};
    long counts[256]{};
  };
  std::vector<Target> targets(ranks.size());
  for (size_t i = 0; i < ranks.size(); ++i) targets[i].rank = ranks[i];
  for (int pass = 0; pass < 8; ++pass) {
    const int shift = 56 - 8 * pass;
    for (Target& t : targets) std::fill(std::begin(t.counts), std::end(t.counts), 0L);
    replay([&](double x) {
      const std::uint64_t key = OrderedKey(x);
      for (Target& t : targets) {
        if (pass == 0 || (key >> (shift + 8)) == t.prefix) ++t.counts[(key >> shift) & 255u];
      }
    });
    for (Target& t : targets) {
      int digit = 0;
      while (digit < 255 && t.rank >= t.counts[digit]) t.rank -= t.counts[digit++];
      t.prefix = (t.prefix << 8) | static_cast<std::uint64_t>(digit);
    }
  }
  std::map<long, double> out;
  for (size_t i = 0; i < ranks.size(); ++i) out[ranks[i]] = FromOrderedKey(targets[i].prefix);
  return out;
}

}  // namespace

void RunningMoments::Add(double x) {
  ++count_;
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(count_);
  m2_ += delta * (x - mean_);
  min_ = std::fmin(min_, x);
  max_ = std::fmax(max_, x);
  if (x == 0.0) ++zeros_;
}

double RunningMoments::variance() const {
  return count_ < 2 ? 0.0 : m2_ / static_cast<double>(count_ - 1);
}

double RunningMoments::sd() const { return std::sqrt(variance()); }

MeanInterval MonteCarloInterval(const RunningMoments& m, double level) {
  MeanInterval out;
  out.mean = m.count() > 0 ? m.mean() : kNaN;
  if (m.count() < 2) {
    out.half_width = kNaN;
    return out;
  }
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(),
                                         0.5 * (1.0 + level));
  out.half_width = z * m.sd() / std::sqrt(static_cast<double>(m.count()));
  return out;
}

MeanInterval ReplicateInterval(const std::vector<RunningMoments>& replicates, double level) {
  RunningMoments means;
  for (const RunningMoments& r : replicates) {
    if (r.count() > 0) means.Add(r.mean());
  }
  MeanInterval out;
  out.mean = means.count() > 0 ? means.mean() : kNaN;
  if (means.count() < 2) {
    out.half_width = kNaN;
    return out;
  }
  const boost::math::students_t_distribution<double> t(static_cast<double>(means.count() - 1));
  out.half_width = boost::math::quantile(t, 0.5 * (1.0 + level)) * means.sd() /
                   std::sqrt(static_cast<double>(means.count()));
  return out;
}

std::vector<double> ExactQuantiles(const ColumnReplay& replay, long n,
                                   const std::vector<double>& probabilities) {
  if (n < 1) throw std::invalid_argument("ExactQuantiles: no values");
  std::vector<long> ranks;
  for (double p : probabilities) {
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("ExactQuantiles: p outside [0, 1]");
    const double h = static_cast<double>(n - 1) * p;
    const long lo = static_cast<long>(std::floor(h));
    ranks.push_back(lo);
    ranks.push_back(std::min(lo + 1, n - 1));
  }
  std::sort(ranks.begin(), ranks.end());
  ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
  const std::map<long, double> x = OrderStatistics(replay, ranks);
  std::vector<double> out;
  for (double p : probabilities) {
    const double h = static_cast<double>(n - 1) * p;
    const long lo = static_cast<long>(std::floor(h));
    const double a = x.at(lo), b = x.at(std::min(lo + 1, n - 1));
    const double f = h - static_cast<double>(lo);
    out.push_back(f == 0.0 ? a : a + f * (b - a));
  }
  return out;
}

Histogram::Histogram(double lower, double upper, int bins)
    : lower_(lower), upper_(upper), counts_(static_cast<size_t>(std::max(bins, 1)), 0) {
  if (!(upper > lower)) upper_ = lower + 1.0;  // a degenerate range: one value
}

void Histogram::Add(double x) {
  ++total_;
  if (!(x >= lower_ && x <= upper_)) return;
  const int i = std::min(bins() - 1, static_cast<int>((x - lower_) / BinWidth()));
  ++counts_[static_cast<size_t>(i)];
}

double Histogram::BinCenter(int i) const { return lower_ + (i + 0.5) * BinWidth(); }

double Histogram::Density(int i) const {
  return total_ == 0 ? 0.0
                     : static_cast<double>(count(i)) / (static_cast<double>(total_) * BinWidth());
}

Histogram2D::Histogram2D(double x_lower, double x_upper, int x_bins, double y_lower,
                         double y_upper, int y_bins)
    : x_(x_lower, x_upper, x_bins),
      y_(y_lower, y_upper, y_bins),
      counts_(static_cast<size_t>(x_.bins()) * static_cast<size_t>(y_.bins()), 0) {}

void Histogram2D::Add(double x, double y) {
  ++total_;
  if (!(x >= x_.lower() && x <= x_.upper() && y >= y_.lower() && y <= y_.upper())) return;
  const int i = std::min(x_.bins() - 1, static_cast<int>((x - x_.lower()) / x_.BinWidth()));
  const int j = std::min(y_.bins() - 1, static_cast<int>((y - y_.lower()) / y_.BinWidth()));
  ++counts_[static_cast<size_t>(i) * static_cast<size_t>(y_.bins()) + static_cast<size_t>(j)];
}

long Histogram2D::count(int i, int j) const {
  return counts_[static_cast<size_t>(i) * static_cast<size_t>(y_.bins()) + static_cast<size_t>(j)];
}

double Histogram2D::Density(int i, int j) const {
  return total_ == 0 ? 0.0
                     : static_cast<double>(count(i, j)) /
                           (static_cast<double>(total_) * x_.BinWidth() * y_.BinWidth());
}

ConvergenceTrace::ConvergenceTrace(int replicates, double growth, double level)
    : replicates_(std::max(replicates, 1)),
      growth_(growth > 1.0 ? growth : 1.05),
      level_(level),
      per_replicate_(static_cast<size_t>(replicates_)) {}

void ConvergenceTrace::Add(double x, int replicate) {
  all_.Add(x);
  per_replicate_[static_cast<size_t>(replicate)].Add(x);
  Skip();
}

void ConvergenceTrace::Skip() {
  ++seen_;
  if (static_cast<double>(seen_) >= next_ && seen_ % replicates_ == 0) {
    Record();
    next_ = std::max(next_ * growth_, static_cast<double>(seen_ + 1));
  }
}

void ConvergenceTrace::Finish() {
  if (seen_ > 0 && (points_.empty() || points_.back().n != seen_)) Record();
}

void ConvergenceTrace::Record() {
  Point p;
  p.n = seen_;
  p.interval = replicates_ > 1 ? ReplicateInterval(per_replicate_, level_)
                               : MonteCarloInterval(all_, level_);
  points_.push_back(p);
}

}  // namespace stickslip::uq
