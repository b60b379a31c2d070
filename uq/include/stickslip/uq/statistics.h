// stickslip/uq/statistics.h — streaming statistics of ensemble outputs.
//
// Everything here takes values one at a time and keeps O(1) memory (or O(bins),
// O(replicates)), so that an ensemble's statistics cost no memory per sample.
// Values must be added in a fixed order (the ensemble adds them in sample
// index order) for the floating-point results to be reproducible bit for bit.
//
//   RunningMoments   count, mean, variance (Welford's update), min, max, the
//                    number of exact zeros
//   MeanInterval     a 95% (or other) confidence interval of the mean:
//                    Monte Carlo: mean +- z_{(1+level)/2} s / sqrt(n)
//                    (normal approximation of the sample mean);
//                    randomised QMC: the mean of R replicate means +-
//                    t_{R-1,(1+level)/2} s_R / sqrt(R), s_R the standard
//                    deviation of the replicate means (Student t: the
//                    replicate means are independent, R is small)
//   ExactQuantiles   exact sample quantiles from a column that can be read
//                    again (a file): radix selection on the bit patterns, 8
//                    passes over the column, 256 counters per wanted order
//                    statistic
//   Histogram, Histogram2D  fixed bins
//   ConvergenceTrace the mean and its interval after n = 1, 2, ... samples,
//                    at geometrically spaced n (the convergence plot)
#ifndef STICKSLIP_UQ_STATISTICS_H_
#define STICKSLIP_UQ_STATISTICS_H_

#include <cstdint>
#include <functional>
#include <vector>

namespace stickslip::uq {

class RunningMoments {
 public:
  void Add(double x);
  long count() const { return count_; }
  double mean() const { return mean_; }
  // Sample variance with n - 1 in the denominator; 0 for fewer than 2 values.
  double variance() const;
  double sd() const;
  double min() const { return min_; }  // +inf when empty
  double max() const { return max_; }  // -inf when empty
  long zeros() const { return zeros_; }  // values exactly 0

 private:
  long count_{0};
  double mean_{0.0}, m2_{0.0};
  double min_{1.0 / 0.0}, max_{-1.0 / 0.0};
  long zeros_{0};
};

struct MeanInterval {
  double mean{0.0};
  double half_width{0.0};  // NaN when it cannot be estimated (n < 2, R < 2)
  double low() const { return mean - half_width; }
  double high() const { return mean + half_width; }
};

// `level` in (0, 1), e.g. 0.95.
MeanInterval MonteCarloInterval(const RunningMoments& m, double level = 0.95);
// One RunningMoments per replicate; replicates without values are left out.
MeanInterval ReplicateInterval(const std::vector<RunningMoments>& replicates,
                               double level = 0.95);

// Calls its argument once for every value of the column, in the same order
// each time it is called (e.g. by reading a file from its start).
using ColumnReplay = std::function<void(const std::function<void(double)>& visit)>;

// The sample quantiles at `probabilities` (each in [0, 1]) of the `n` values
// the replay yields, with linear interpolation between order statistics
// (Hyndman and Fan's type 7, numpy's default): h = (n - 1) p, Q = x_(floor h)
// + (h - floor h)(x_(floor h + 1) - x_(floor h)), x_(0) the smallest. Exact:
// the order statistics are found by selection, not estimated. Values must
// not be NaN; n >= 1; the replay must yield exactly n values.
std::vector<double> ExactQuantiles(const ColumnReplay& replay, long n,
                                   const std::vector<double>& probabilities);

// `bins` equal bins over [lower, upper]; values outside are counted in
// underflow / overflow, the upper edge belongs to the last bin.
class Histogram {
 public:
  Histogram(double lower, double upper, int bins);
  void Add(double x);
  int bins() const { return static_cast<int>(counts_.size()); }
  double lower() const { return lower_; }
  double upper() const { return upper_; }
  double BinCenter(int i) const;
  double BinWidth() const { return (upper_ - lower_) / bins(); }
  long count(int i) const { return counts_[static_cast<size_t>(i)]; }
  long total() const { return total_; }  // every Add, in range or not
  // count / (total * width): integrates to the in-range fraction.
  double Density(int i) const;

 private:
  double lower_, upper_;
  std::vector<long> counts_;
  long total_{0};
};

class Histogram2D {
 public:
  Histogram2D(double x_lower, double x_upper, int x_bins, double y_lower, double y_upper,
              int y_bins);
  void Add(double x, double y);
  const Histogram& x_axis() const { return x_; }
  const Histogram& y_axis() const { return y_; }
  long count(int i, int j) const;
  long total() const { return total_; }
  // count / (total * cell area).
  double Density(int i, int j) const;

 private:
  Histogram x_, y_;  // only their binning is used
  std::vector<long> counts_;
  long total_{0};
};

// The running mean with its interval, recorded after the n-th value at
// n = 2, 3, ... growing by a factor `growth` > 1 (and at Finish()).
// Monte Carlo: each value is one sample. Randomised QMC (replicates R > 1):
// value k belongs to replicate k mod R, and a point is recorded only after
// complete rounds of R values, from each replicate's first m points.
class ConvergenceTrace {
 public:
  struct Point {
    long n{0};
    MeanInterval interval;
  };
  explicit ConvergenceTrace(int replicates = 1, double growth = 1.05, double level = 0.95);
  // The next value in index order; `replicate` in [0, replicates). A sample
  // that has no value (a failed run) is passed as Skip.
  void Add(double x, int replicate);
  void Skip();
  void Finish();
  const std::vector<Point>& points() const { return points_; }

 private:
  void Record();
  int replicates_;
  double growth_, level_;
  long seen_{0};
  double next_{2.0};
  RunningMoments all_;
  std::vector<RunningMoments> per_replicate_;
  std::vector<Point> points_;
};

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_STATISTICS_H_
