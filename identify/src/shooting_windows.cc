#include "shooting_windows.h"

#include <algorithm>
#include <cmath>

namespace stickslip::identify::internal {

namespace {

// Value and slope at t[i] of the least-squares quadratic through the samples
// [i - h, i + h] (clipped to the trace; a line if fewer than 4 remain).
void LocalQuadratic(const std::vector<double>& t, const std::vector<double>& y, int i, int h,
                    double* value, double* slope) {
  const int n = static_cast<int>(t.size());
  const int lo = std::max(0, i - h), hi = std::min(n - 1, i + h);
  const int degree = hi - lo + 1 >= 4 ? 2 : (hi - lo + 1 >= 2 ? 1 : 0);
  // Normal equations in u = (t - t_i) / scale, well conditioned.
  const double scale = std::max(t[static_cast<size_t>(hi)] - t[static_cast<size_t>(lo)], 1e-300);
  double s[5] = {0, 0, 0, 0, 0}, b[3] = {0, 0, 0};
  for (int k = lo; k <= hi; ++k) {
    const double u = (t[static_cast<size_t>(k)] - t[static_cast<size_t>(i)]) / scale;
    double p = 1.0;
    for (int m = 0; m < 5; ++m, p *= u) {
      s[m] += p;
      if (m < 3) b[m] += p * y[static_cast<size_t>(k)];
    }
  }
  const int m = degree + 1;
  double a[3][4];
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < m; ++c) a[r][c] = s[r + c];
    a[r][m] = b[r];
  }
  // Gaussian elimination with partial pivoting on the m x m system.
  for (int c = 0; c < m; ++c) {
    int piv = c;
    for (int r = c + 1; r < m; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    }
    for (int q = 0; q <= m; ++q) std::swap(a[c][q], a[piv][q]);
    for (int r = 0; r < m; ++r) {
      if (r == c || a[c][c] == 0.0) continue;
      const double f = a[r][c] / a[c][c];
      for (int q = c; q <= m; ++q) a[r][q] -= f * a[c][q];
    }
  }
  double coef[3] = {0, 0, 0};
  for (int r = 0; r < m; ++r) coef[r] = a[r][r] != 0.0 ? a[r][m] / a[r][r] : 0.0;
  *value = coef[0];
  *slope = coef[1] / scale;
}

double At(const std::vector<double>& v, int i) {
  return v.empty() ? 0.0 : v[static_cast<size_t>(i)];
}

// The stuck run [*a, *b) through sample i (stuck[i] must be 1).
void RunThrough(const std::vector<char>& stuck, int i, int* a, int* b) {
  const int n = static_cast<int>(stuck.size());
  *a = i;
  *b = i + 1;
  while (*a > 0 && stuck[static_cast<size_t>(*a - 1)]) --*a;
  while (*b < n && stuck[static_cast<size_t>(*b)]) ++*b;
}

// The stuck runs [a, b) of the trace.
std::vector<std::pair<int, int>> StuckRuns(const std::vector<char>& stuck) {
  std::vector<std::pair<int, int>> runs;
  const int n = static_cast<int>(stuck.size());
  for (int i = 0; i < n;) {
    if (!stuck[static_cast<size_t>(i)]) {
      ++i;
      continue;
    }
    int a = i, b = i + 1;
    RunThrough(stuck, i, &a, &b);
    runs.emplace_back(a, b);
    i = b;
  }
  return runs;
}

// The interior of a run: `margin` samples, and a quarter of the run, in
// from each end (the detected run overlaps the slow motion just before a
// stick onset and just after an exit by a few samples). Empty (lo > hi) if
// the run is shorter than 4 margins: a run that short may be a slip that
// only nearly stops (at mu = 0.6 the speed dips to ~0.05 rad/s for ~20 ms
// without sticking), not a stick.
std::pair<int, int> Interior(const std::pair<int, int>& run, int margin) {
  const int length = run.second - run.first;
  if (length < 4 * margin) return {run.first + length, run.first};
  const int m = std::max(margin, length / 4);
  return {run.first + m, run.second - 1 - m};
}

// The boundary near sample `b` within [lo, hi]: in the stuck run whose
// interior comes nearest b, the interior sample nearest the run's centre;
// else the sample of the fastest angle change; else b.
int ChooseBoundary(const Trace& trace, const std::vector<std::pair<int, int>>& runs, int b,
                   int lo, int hi, int margin) {
  int best = -1, best_distance = 0;
  for (const auto& run : runs) {
    const auto [a, e] = Interior(run, margin);
    const int from = std::max(a, lo), to = std::min(e, hi);
    if (from > to) continue;
    const int centre = std::min(std::max((run.first + run.second) / 2, from), to);
    const int distance = std::abs(centre - b);
    if (best < 0 || distance < best_distance) best = centre, best_distance = distance;
  }
  if (best >= 0) return best;
  if (!trace.has_angle()) return b;
  const int n = static_cast<int>(trace.size());
  const int h = 5;
  double fastest = -1.0;
  best = b;
  for (int i = std::max(lo, h); i <= std::min(hi, n - 1 - h); ++i) {
    const double rate = std::fabs(trace.angle[static_cast<size_t>(i + h)] -
                                  trace.angle[static_cast<size_t>(i - h)]) /
                        (trace.t[static_cast<size_t>(i + h)] - trace.t[static_cast<size_t>(i - h)]);
    if (rate > fastest) fastest = rate, best = i;
  }
  return best;
}

int NearestSample(const std::vector<double>& t, double time) {
  const auto it = std::lower_bound(t.begin(), t.end(), time);
  int i = static_cast<int>(it - t.begin());
  if (i >= static_cast<int>(t.size())) return static_cast<int>(t.size()) - 1;
  if (i > 0 && time - t[static_cast<size_t>(i - 1)] < t[static_cast<size_t>(i)] - time) --i;
  return i;
}

}  // namespace

double StuckNoiseSigma(const std::vector<double>& angle, double channel_sigma) {
  const double sigma = EstimateNoiseSigma(angle);
  return channel_sigma > 0.0 ? std::min(sigma, channel_sigma) : sigma;
}

double StuckRange(double sigma_angle, double angle_scale) {
  return 6.0 * sigma_angle + 1e-12 * (1.0 + std::fabs(angle_scale));
}

std::vector<char> StuckSamples(const Trace& trace, const StuckOptions& options) {
  std::vector<char> stuck;
  if (!trace.has_angle()) return stuck;
  const int n = static_cast<int>(trace.size());
  const int m = std::max(options.min_samples, 2);
  stuck.assign(static_cast<size_t>(n), 0);
  // Every run of m consecutive samples within the range marks its samples.
  for (int j = 0; j + m <= n; ++j) {
    double lo = trace.angle[static_cast<size_t>(j)], hi = lo;
    for (int k = j + 1; k < j + m; ++k) {
      lo = std::min(lo, trace.angle[static_cast<size_t>(k)]);
      hi = std::max(hi, trace.angle[static_cast<size_t>(k)]);
    }
    if (hi - lo <= options.range) {
      for (int k = j; k < j + m; ++k) stuck[static_cast<size_t>(k)] = 1;
    }
  }
  return stuck;
}

void DataState(const Trace& trace, const std::vector<char>& stuck, int i,
               const FallbackStates& fallback, WindowPlan* w) {
  const int n = static_cast<int>(trace.size());
  if (trace.has_angle() && w->stick) {
    // The mean angle over the run's interior (or the whole run if short).
    std::pair<int, int> run(i, i + 1);
    RunThrough(stuck, i, &run.first, &run.second);
    std::pair<int, int> in = Interior(run, 0);
    if (in.first > in.second) in = {run.first, run.second - 1};
    double sum = 0.0;
    for (int k = in.first; k <= in.second; ++k) sum += trace.angle[static_cast<size_t>(k)];
    w->alpha = sum / (in.second - in.first + 1);
    w->omega = 0.0;
  } else if (trace.has_angle()) {
    // Half-width: 10 samples, fewer where the angle turns by more than
    // 0.1 rad over them (a quadratic cannot follow the friction's |sin|
    // over a fast half turn), at least 3.
    LocalQuadratic(trace.t, trace.angle, i, std::min(3, n - 1), &w->alpha, &w->omega);
    const double dt = n > 1 ? (trace.t.back() - trace.t.front()) / (n - 1) : 1.0;
    const double reach = 0.1 / std::max(std::fabs(w->omega) * dt, 1e-300);
    const int h = static_cast<int>(std::min(10.0, std::max(3.0, std::floor(reach))));
    if (h > 3) LocalQuadratic(trace.t, trace.angle, i, std::min(h, n - 1), &w->alpha, &w->omega);
  } else {
    w->alpha = At(fallback.alpha, i);
    w->omega = w->stick ? 0.0 : At(fallback.omega, i);
  }
  if (trace.has_current()) {
    double slope = 0.0;
    LocalQuadratic(trace.t, trace.current, i, std::min(3, n - 1), &w->c, &slope);
  } else {
    w->c = At(fallback.c, i);
  }
}

std::vector<double> NominalBoundaries(const Trace& trace, double window) {
  const double t0 = trace.t.front(), duration = trace.t.back() - t0;
  const int count = std::max(1, static_cast<int>(std::lround(duration / window)));
  std::vector<double> b;
  for (int k = 1; k < count; ++k) b.push_back(t0 + duration * k / count);
  return b;
}

std::vector<WindowPlan> PlanWindows(const Trace& trace, const WindowPlanOptions& options,
                                    const FallbackStates& fallback) {
  const std::vector<double>& t = trace.t;
  const int n = static_cast<int>(t.size());
  const std::vector<char> stuck = StuckSamples(trace, options.stuck);
  const std::vector<std::pair<int, int>> runs = StuckRuns(stuck);
  const std::vector<double> nominal =
      options.boundaries.empty() ? NominalBoundaries(trace, options.window) : options.boundaries;
  std::vector<int> starts = {0};
  for (size_t k = 0; k < nominal.size(); ++k) {
    const double at = nominal[k];
    // Reach: a fraction of the gap to the nearer nominal neighbour.
    const double before = at - (k > 0 ? nominal[k - 1] : t.front());
    const double after = (k + 1 < nominal.size() ? nominal[k + 1] : t.back()) - at;
    const double reach = options.boundary_search * std::min(before, after);
    const int lo = std::max(NearestSample(t, at - reach), starts.back() + options.min_samples);
    const int hi = std::min(NearestSample(t, at + reach), n - options.min_samples);
    if (lo > hi) continue;
    const int b = std::min(std::max(NearestSample(t, at), lo), hi);
    starts.push_back(ChooseBoundary(trace, runs, b, lo, hi, options.margin));
  }
  std::vector<WindowPlan> windows;
  for (size_t k = 0; k < starts.size(); ++k) {
    WindowPlan w;
    w.first = starts[k];
    w.end = k + 1 < starts.size() ? starts[k + 1] : n;
    w.stick = false;
    for (const auto& run : runs) {
      const auto [a, e] = Interior(run, options.margin);
      // The first window starts in stick if the trace does (a run from
      // sample 0); later ones if placed inside a run's interior.
      w.stick = w.stick || (w.first == 0 ? run.first == 0 : (w.first >= a && w.first <= e));
    }
    DataState(trace, stuck, w.first, fallback, &w);
    w.alpha_data = w.alpha, w.omega_data = w.omega, w.c_data = w.c;
    windows.push_back(w);
  }
  return windows;
}

VoltageProfile ShiftedVoltage(const VoltageProfile& v, double t0, double t1) {
  if (t0 == 0.0 || v.kind != VoltageKind::kPiecewiseLinear || v.periodic) {
    return TimeShifted(v, t0);
  }
  // The knots around [t0, t1] only (the profile is held constant outside).
  size_t lo = static_cast<size_t>(std::upper_bound(v.times.begin(), v.times.end(), t0) -
                                  v.times.begin());
  lo = lo > 0 ? lo - 1 : 0;
  size_t hi = static_cast<size_t>(std::lower_bound(v.times.begin(), v.times.end(), t1) -
                                  v.times.begin());
  hi = std::min(hi + 1, v.times.size());
  if (hi - lo < 2) hi = std::min(lo + 2, v.times.size()), lo = hi - 2;
  VoltageProfile s = v;
  s.times.assign(v.times.begin() + static_cast<long>(lo), v.times.begin() + static_cast<long>(hi));
  s.values.assign(v.values.begin() + static_cast<long>(lo), v.values.begin() + static_cast<long>(hi));
  return TimeShifted(s, t0);
}

}  // namespace stickslip::identify::internal
