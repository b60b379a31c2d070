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

// One direction of the path.
struct Side {
  bool open{true};
  double bound_z{0.0};
  std::vector<ProfilePoint> points;
  double lowest{0.0};  // smallest (C_p - C_min) / s^2 seen (< 0: a better point)
  std::string message;
};

struct PathSetup {
  int k{0};
  const Slot* slot{nullptr};
  const std::vector<double>* x_hat{nullptr};
  double objective_hat{0.0};
  double s2{1.0};
  double step{0.0};  // in z
  int max_steps{1};
};

Side WalkSide(const ProfileRefit& refit, const PathSetup& p, int direction) {
  Side side;
  const Slot& slot = *p.slot;
  const size_t k = static_cast<size_t>(p.k);
  const double z_hat = (*p.x_hat)[k];
  std::vector<double> prev = *p.x_hat, prev2 = *p.x_hat;
  double z_prev = z_hat, r_prev = 0.0;
  side.bound_z = z_hat;
  for (int j = 1; j <= p.max_steps; ++j) {
    double zk = z_hat + direction * j * p.step;
    bool at_bound = false;
    if (zk < slot.z_lower) zk = slot.z_lower, at_bound = true;
    if (zk > slot.z_upper) zk = slot.z_upper, at_bound = true;
    if (zk == z_prev) break;
    // Warm start: the previous point, extrapolated along the path.
    std::vector<double> x = prev;
    if (j >= 2) {
      for (size_t i = 0; i < x.size(); ++i) x[i] += prev[i] - prev2[i];
    }
    x[k] = zk;
    double cost = 0.0;
    int iterations = 0;
    std::string error;
    ProfilePoint point;
    point.value = slot.ToPhysical(zk);
    point.ok = refit.refit(p.k, &x, &cost, &iterations, &error);
    point.iterations = iterations;
    if (!point.ok) {
      side.message = "re-optimisation at " + p.slot->name + " = " + FormatNumber(point.value, 6) +
                     " failed: " + error;
      side.points.push_back(point);
      break;
    }
    point.delta_cost = (cost - p.objective_hat) / p.s2;
    side.points.push_back(point);
    side.lowest = std::min(side.lowest, point.delta_cost);
    const double r = std::sqrt(2.0 * std::max(point.delta_cost, 0.0));
    if (point.delta_cost >= kHalfChi2) {
      // The signed root is close to linear in z: interpolate its crossing.
      const double t = r > r_prev ? (kZ95 - r_prev) / (r - r_prev) : 1.0;
      side.bound_z = z_prev + std::min(std::max(t, 0.0), 1.0) * (zk - z_prev);
      side.open = false;
      return side;
    }
    side.bound_z = zk;
    z_prev = zk, r_prev = r;
    prev2 = prev, prev = x;
    if (at_bound) break;
  }
  return side;
}

double StepInZ(const Slot& s, const ParameterEstimate& est, double z, double step) {
  const double se_z = s.log_space ? est.std_error / est.estimate : est.std_error / s.scale;
  if (std::isfinite(se_z) && se_z > 0.0) return step * se_z;
  return 0.05 * std::max(std::fabs(z), 1.0);  // no usable SE: 5% steps
}

void Check(const ProfileOptions& o, const Side& low, const Side& high, ParameterProfile* pr,
           FitReport* report) {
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
  const double lowest = std::min(low.lowest, high.lowest);
  if (lowest < -0.01) {
    report->warnings.push_back("profile of " + n + " found a cost " +
                               FormatNumber(-lowest, 3) +
                               " residual variances below the fit's: the fit had not "
                               "converged to the minimum");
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
    const Side low = WalkSide(refit, p, -1);
    const Side high = WalkSide(refit, p, +1);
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
    pr.points.push_back(centre);
    pr.points.insert(pr.points.end(), high.points.begin(), high.points.end());
    pr.ok = low.message.empty() && high.message.empty();
    pr.message = low.message.empty() ? high.message : low.message;
    if (!pr.ok) report->warnings.push_back("profile of " + name + ": " + pr.message);
    Check(o, low, high, &pr, report);
    pr.simulations = refit.simulations() - sims0;
    pr.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report->profiles.push_back(pr);
  }
}

}  // namespace stickslip::identify::internal
