// The profile-likelihood path (stickslip/identify/profile.h).
#include "profile_path.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "stickslip/format.h"

namespace stickslip::identify::internal {

namespace {

constexpr double kHalfChi2 = 1.9207294103470618;  // chi^2_1(0.95) / 2
constexpr double kZ95 = 1.959963984540054;        // its signed root

// One direction of the path, resumable: the points so far (z and the
// re-optimised cost), and what the next step starts from.
struct Side {
  int direction{1};
  int steps{0};
  std::vector<double> z, cost;
  std::vector<ProfilePoint> points;  // value, ok, iterations (delta set at the end)
  std::vector<double> prev, prev2;   // the last two solutions (warm start)
  bool stopped{false};               // a bound, a failed re-optimisation or max_steps
  bool open{true};
  double bound_z{0.0};
  std::string message;
};

struct PathSetup {
  std::vector<double> direction;  // dx/dz_k predicted (empty: none)
  int k{0};
  const Slot* slot{nullptr};
  const std::vector<double>* x_hat{nullptr};
  double objective_hat{0.0};
  double s2{1.0};
  double step{0.0};  // in z
  int max_steps{1};
};

Side StartSide(const PathSetup& p, int direction) {
  Side side;
  side.direction = direction;
  side.prev = side.prev2 = *p.x_hat;
  return side;
}

// Steps on until the cost exceeds reference + 1.92 s^2 (or the side stops).
void Walk(const ProfileRefit& refit, const PathSetup& p, double reference, Side* side) {
  const Slot& slot = *p.slot;
  const size_t k = static_cast<size_t>(p.k);
  const double z_hat = (*p.x_hat)[k];
  while (!side->stopped) {
    if (!side->cost.empty() && side->cost.back() - reference >= kHalfChi2 * p.s2) return;
    if (side->steps >= p.max_steps) {
      side->stopped = true;
      return;
    }
    const int j = ++side->steps;
    double zk = z_hat + side->direction * j * p.step;
    bool at_bound = false;
    if (zk < slot.z_lower) zk = slot.z_lower, at_bound = true;
    if (zk > slot.z_upper) zk = slot.z_upper, at_bound = true;
    const double z_prev = side->z.empty() ? z_hat : side->z.back();
    if (zk == z_prev) {
      side->stopped = true;
      return;
    }
    // Warm start: the previous point, extrapolated along the path.
    std::vector<double> x = side->prev;
    if (j >= 2) {
      for (size_t i = 0; i < x.size(); ++i) x[i] += side->prev[i] - side->prev2[i];
    } else if (p.direction.size() == x.size()) {
      for (size_t i = 0; i < x.size(); ++i) x[i] += (zk - z_hat) * p.direction[i];
    }
    x[k] = zk;
    double cost = 0.0;
    std::string error;
    ProfilePoint point;
    point.value = slot.ToPhysical(zk);
    point.ok = refit.refit(p.k, &x, &cost, &point.iterations, &error);
    if (!point.ok) {
      side->message = "re-optimisation at " + slot.name + " = " + FormatNumber(point.value, 6) +
                      " failed: " + error;
      side->points.push_back(point);
      side->stopped = true;
      return;
    }
    side->points.push_back(point);
    side->z.push_back(zk);
    side->cost.push_back(cost);
    side->prev2 = side->prev;
    side->prev = x;
    if (at_bound) side->stopped = true;
  }
}

// The side's bound against the lowest cost c_min: where the signed root
// sqrt(2 (C_p - c_min) / s^2), close to linear in z, crosses 1.96 between
// the last point below the threshold (or the estimate) and the first above.
void Bound(const PathSetup& p, double c_min, Side* side) {
  double z_in = (*p.x_hat)[static_cast<size_t>(p.k)];
  double r_in = std::sqrt(2.0 * std::max(p.objective_hat - c_min, 0.0) / p.s2);
  side->open = true;
  side->bound_z = side->z.empty() ? z_in : side->z.back();
  for (size_t i = 0; i < side->z.size(); ++i) {
    const double r = std::sqrt(2.0 * std::max(side->cost[i] - c_min, 0.0) / p.s2);
    if (r >= kZ95) {
      const double t = r > r_in ? (kZ95 - r_in) / (r - r_in) : 1.0;
      side->bound_z = z_in + std::min(std::max(t, 0.0), 1.0) * (side->z[i] - z_in);
      side->open = false;
      return;
    }
    z_in = side->z[i], r_in = r;
  }
}

double Lowest(const Side& side, double c) {
  for (double v : side.cost) c = std::min(c, v);
  return c;
}

double StepInZ(const Slot& s, const ParameterEstimate& est, double z, double step) {
  const double se_z = s.log_space ? est.std_error / est.estimate : est.std_error / s.scale;
  if (std::isfinite(se_z) && se_z > 0.0) return step * se_z;
  return 0.05 * std::max(std::fabs(z), 1.0);  // no usable SE: 5% steps
}

void Check(const ProfileOptions& o, ParameterProfile* pr, FitReport* report) {
  const double half = 0.5 * (pr->covariance_high - pr->covariance_low);
  if (std::isfinite(half) && half > 0.0) {
    pr->disagreement = std::max(std::fabs(pr->ci95_low - pr->covariance_low),
                                std::fabs(pr->ci95_high - pr->covariance_high)) / half;
  } else {
    pr->disagreement = std::numeric_limits<double>::infinity();
  }
  pr->agrees = pr->disagreement <= o.disagreement;
  const std::string& n = pr->name;
  if (pr->low_open || pr->high_open) {
    report->warnings.push_back(
        "profile of " + n + ": the likelihood-ratio threshold was not reached on the " +
        (pr->low_open && pr->high_open ? std::string("both sides")
                                       : std::string(pr->low_open ? "lower" : "upper") + " side") +
        " within " + std::to_string(o.max_steps) + " steps (or at a bound); the interval is open there");
  }
  if (!pr->agrees) {
    report->warnings.push_back(
        "profile and covariance intervals of " + n + " disagree: profile [" +
        FormatNumber(pr->ci95_low, 6) + ", " + FormatNumber(pr->ci95_high, 6) + "], covariance [" +
        FormatNumber(pr->covariance_low, 6) + ", " + FormatNumber(pr->covariance_high, 6) +
        "] (" + FormatNumber(100.0 * pr->disagreement, 3) +
        "% of the covariance half-width); the cost is not quadratic in " + n +
        " over its interval: trust the profile");
  }
  if (pr->lowest < -0.01) {
    report->warnings.push_back(
        "profile of " + n + " found a cost " + FormatNumber(-pr->lowest, 3) +
        " residual variances below the fit's (the estimate is about " +
        FormatNumber(std::sqrt(-2.0 * pr->lowest), 2) +
        " SE from the minimum): the fit had not converged; the profile interval is "
        "taken about the lower minimum");
  }
}

}  // namespace

void ProfileParameters(const ProfileRefit& refit, const std::vector<Slot>& slots,
                       const std::vector<double>& x_hat, double objective_hat,
                       const FitOptions& options, FitReport* report) {
  const ProfileOptions& o = options.profile;
  for (const std::string& name : o.parameters) {
    const auto t0 = std::chrono::steady_clock::now();
    const long sims0 = refit.simulations();
    ParameterProfile pr;
    pr.name = name;
    int k = -1;
    for (size_t i = 0; i < slots.size(); ++i) {
      if (slots[i].name == name) k = static_cast<int>(i);
    }
    if (k < 0) {
      pr.message = "no fitted parameter " + name;
      report->warnings.push_back("profile: " + pr.message);
      report->profiles.push_back(pr);
      continue;
    }
    const ParameterEstimate& est = report->parameters[static_cast<size_t>(k)];
    PathSetup p;
    p.k = k;
    p.slot = &slots[static_cast<size_t>(k)];
    p.x_hat = &x_hat;
    p.objective_hat = objective_hat;
    p.s2 = report->residual_variance > 0.0 ? report->residual_variance : 1.0;
    p.step = StepInZ(*p.slot, est, x_hat[static_cast<size_t>(k)], o.step);
    p.max_steps = o.max_steps;
    if (refit.direction) p.direction = refit.direction(k);
    // Both sides against the lowest cost seen (the estimate's, or lower if
    // the path finds one); a side is walked on if that moved its threshold.
    Side low = StartSide(p, -1), high = StartSide(p, +1);
    double c_min = p.objective_hat;
    for (int round = 0; round < 3; ++round) {
      Walk(refit, p, c_min, &low);
      c_min = Lowest(low, c_min);
      Walk(refit, p, c_min, &high);
      c_min = Lowest(high, c_min);
      const bool low_done = low.stopped || (!low.cost.empty() && low.cost.back() - c_min >= kHalfChi2 * p.s2);
      const bool high_done = high.stopped || (!high.cost.empty() && high.cost.back() - c_min >= kHalfChi2 * p.s2);
      if (low_done && high_done) break;
    }
    Bound(p, c_min, &low);
    Bound(p, c_min, &high);
    for (Side* side : {&low, &high}) {
      size_t i = 0;
      for (ProfilePoint& q : side->points) {
        if (q.ok) q.delta_cost = (side->cost[i++] - c_min) / p.s2;
      }
    }
    pr.lowest = (c_min - p.objective_hat) / p.s2;
    pr.ci95_low = p.slot->ToPhysical(low.bound_z);
    pr.ci95_high = p.slot->ToPhysical(high.bound_z);
    pr.low_open = low.open;
    pr.high_open = high.open;
    pr.covariance_low = est.ci95_low;
    pr.covariance_high = est.ci95_high;
    for (auto it = low.points.rbegin(); it != low.points.rend(); ++it) pr.points.push_back(*it);
    ProfilePoint centre;
    centre.value = est.estimate;
    centre.ok = true;
    centre.delta_cost = pr.lowest < 0.0 ? -pr.lowest : 0.0;
    pr.points.push_back(centre);
    pr.points.insert(pr.points.end(), high.points.begin(), high.points.end());
    pr.ok = low.message.empty() && high.message.empty();
    pr.message = low.message.empty() ? high.message : low.message;
    if (!pr.ok) report->warnings.push_back("profile of " + name + ": " + pr.message);
    Check(o, &pr, report);
    pr.simulations = refit.simulations() - sims0;
    pr.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report->profiles.push_back(pr);
  }
}

}  // namespace stickslip::identify::internal
