// The recorded voltage as the simulation's input (experiment.h, VoltageInput):
// raw, or a Fourier series fitted to a noisy column.
//
// Errors in variables. Driving the model piecewise-linearly through a
// noisy voltage column feeds that noise into the simulated current (the
// armature follows v within l/r, so sigma_v / r of current noise per
// sample) and into the motion, and the fit bends mu, b_m, k_e to follow
// it. A command signal is smooth; so the column is replaced by the
// smooth profile that explains it: a Fourier series v0 + sum_k a_k
// cos(k w t) + b_k sin(k w t) whose base frequency w is the periodogram's
// peak refined by golden-section search on the residual, with K harmonics
// chosen by BIC (K <= 20, k w below the Nyquist frequency). Its
// coefficients are determined to sigma_v / sqrt(N / 2), far below the
// column's noise, so their error is left out of the parameters'
// uncertainty. If the series leaves residuals above 1.5 sigma_v (the
// command is not periodic), the raw column is used and a warning says so.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "fit_stages.h"
#include "stickslip/format.h"

namespace stickslip::identify::internal {

namespace {

struct SeriesFit {
  double rss{std::numeric_limits<double>::infinity()};
  Eigen::VectorXd coef;  // v0, a_1, b_1, ..., a_K, b_K
};

SeriesFit FitSeries(const std::vector<double>& t, const std::vector<double>& v, double w,
                    int k_max) {
  const int n = static_cast<int>(t.size());
  const int p = 2 * k_max + 1;
  Eigen::MatrixXd a(n, p);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0;
    for (int k = 1; k <= k_max; ++k) {
      a(i, 2 * k - 1) = std::cos(k * w * t[static_cast<size_t>(i)]);
      a(i, 2 * k) = std::sin(k * w * t[static_cast<size_t>(i)]);
    }
    y(i) = v[static_cast<size_t>(i)];
  }
  SeriesFit f;
  f.coef = a.colPivHouseholderQr().solve(y);
  f.rss = (a * f.coef - y).squaredNorm();
  return f;
}

// Golden-section search of the base frequency in [lo, hi] for K harmonics.
double RefineFrequency(const std::vector<double>& t, const std::vector<double>& v, double lo,
                       double hi, int k) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = FitSeries(t, v, x1, k).rss, f2 = FitSeries(t, v, x2, k).rss;
  for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = FitSeries(t, v, x1, k).rss;
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = FitSeries(t, v, x2, k).rss;
    }
  }
  return 0.5 * (lo + hi);
}

// The periodogram's peak over w_j = 2 pi j / T, j = 1 .. N/2 (direct sums).
double PeakFrequency(const std::vector<double>& t, const std::vector<double>& v) {
  const size_t n = t.size();
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(n);
  const double span = t.back() - t.front();
  double best = 0.0, best_w = 2.0 * M_PI / span;
  for (size_t j = 1; j <= n / 2; ++j) {
    const double w = 2.0 * M_PI * static_cast<double>(j) / span;
    double c = 0.0, s = 0.0;
    for (size_t i = 0; i < n; ++i) {
      c += (v[i] - mean) * std::cos(w * t[i]);
      s += (v[i] - mean) * std::sin(w * t[i]);
    }
    if (c * c + s * s > best) best = c * c + s * s, best_w = w;
  }
  return best_w;
}

}  // namespace

bool RecordedVoltageProfile(const Experiment& x, const Trace& tr, VoltageProfile* profile,
                            VoltageFitInfo* info, std::string* error) {
  (void)error;
  info->sigma = EstimateNoiseSigma(tr.voltage);
  double sigma_c = x.sigma_current > 0.0 ? x.sigma_current : EstimateNoiseSigma(tr.current);
  const double injected = info->sigma / x.scenario.model.r;
  bool smooth = x.voltage_input == VoltageInput::kSmooth;
  if (x.voltage_input == VoltageInput::kAuto) {
    smooth = tr.has_current() && sigma_c > 0.0 ? injected > 0.2 * sigma_c : info->sigma > 0.0;
  }
  if (!smooth || tr.size() < 8 || !(info->sigma > 0.0)) return true;
  const double span = tr.t.back() - tr.t.front();
  const double nyquist = M_PI * static_cast<double>(tr.size() - 1) / span;
  const double w0 = PeakFrequency(tr.t, tr.voltage);
  const double step = 2.0 * M_PI / span;
  double w = RefineFrequency(tr.t, tr.voltage, std::max(w0 - step, 0.5 * step), w0 + step, 1);
  const int n = static_cast<int>(tr.size());
  int best_k = 1;
  double best_bic = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 20 && k * w < nyquist && 2 * k + 1 < n / 4; ++k) {
    const double rss = FitSeries(tr.t, tr.voltage, w, k).rss;
    const double bic = n * std::log(rss / n) + (2 * k + 2) * std::log(static_cast<double>(n));
    if (bic < best_bic) best_bic = bic, best_k = k;
  }
  w = RefineFrequency(tr.t, tr.voltage, w * (1.0 - 1e-3), w * (1.0 + 1e-3), best_k);
  const SeriesFit f = FitSeries(tr.t, tr.voltage, w, best_k);
  info->rms = std::sqrt(f.rss / n);
  info->harmonics = best_k;
  info->omega = w;
  if (info->rms > 1.5 * info->sigma) {
    info->note = "the recorded voltage is noisy (sigma " + FormatNumber(info->sigma, 3) +
                 " V, " + FormatNumber(injected, 3) +
                 " A of current noise through r) and no Fourier series explains it (RMS " +
                 FormatNumber(info->rms, 3) +
                 " V): driven by the raw column, whose noise biases the estimates";
    info->warn = true;
    return true;
  }
  std::vector<double> a, b;
  for (int k = 1; k <= best_k; ++k) {
    a.push_back(f.coef(2 * k - 1));
    b.push_back(f.coef(2 * k));
  }
  *profile = VoltageProfile::Fourier(f.coef(0), w, a, b);
  info->smoothed = true;
  info->note = "recorded voltage smoothed: noise " + FormatNumber(info->sigma, 3) +
               " V replaced by a Fourier series (base " + FormatNumber(w, 6) + " rad/s, " +
               std::to_string(best_k) + " harmonics, RMS " + FormatNumber(info->rms, 3) +
               " V from the column)";
  return true;
}

}  // namespace stickslip::identify::internal
