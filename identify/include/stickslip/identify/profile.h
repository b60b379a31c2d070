// stickslip/identify/profile.h — profile-likelihood intervals (part of
// FitOptions and FitReport, fit_options.h and fit_report.h).
//
// For a named parameter theta_k the profile is the cost minimised over all
// the other coordinates (the other parameters and, in multiple shooting,
// every window state) with theta_k held at psi:
//
//   C_p(psi) = min over the rest of C,   C_p(theta_k hat) = C_min.
//
// With Gaussian noise of variance s^2 (the fit's residual variance),
// 2 (C_p - C_min) / s^2 is asymptotically chi^2 with one degree of freedom,
// so the 95% profile interval is { psi : C_p(psi) - C_min <= 1.92 s^2 }
// (chi^2_1(0.95) / 2 = 1.9207; the residual variance accounts for weights
// that are not exactly the noise sd). Unlike z +- 1.96 SE it follows the
// cost's real shape: asymmetric where the model is nonlinear in theta_k,
// wider where the quadratic approximation is too optimistic.
//
// The path. From the estimate, in each direction, psi steps by `step`
// covariance SEs (in the fitted coordinate z); at each point the other
// coordinates are re-optimised (Levenberg-Marquardt at the final settings,
// warm-started from the previous point, extrapolated linearly from the two
// before it) until C_p - C_min exceeds 1.92 s^2; the bound is where the
// signed root sqrt(2 (C_p - C_min) / s^2) crosses 1.96, interpolated
// linearly between the last two points. A side that does not cross within
// max_steps (or reaches a bound of theta_k) is open: the interval is
// reported to the bound and a warning says so.
//
// Check. Each side of the profile interval is compared with the covariance
// interval's: a difference above `disagreement` times the covariance
// half-width is a warning naming the parameter (the quadratic
// approximation behind the SE does not hold there).
#ifndef STICKSLIP_IDENTIFY_PROFILE_H_
#define STICKSLIP_IDENTIFY_PROFILE_H_

#include <string>
#include <vector>

namespace stickslip::identify {

struct ProfileOptions {
  // Parameters to profile, by fitted name ("mu", "c0[1]"); empty = none.
  std::vector<std::string> parameters;
  double step{0.75};         // path step in covariance SEs, in (0, 10]
  int max_steps{8};          // per direction, >= 1
  double disagreement{0.2};  // warning threshold, > 0 (see above)

  bool IsValid(std::string* error) const;
};

struct ProfilePoint {
  double value{0.0};       // psi, physical units
  double delta_cost{0.0};  // (C_p(psi) - lowest cost on the path) / s^2
  bool ok{false};          // the re-optimisation succeeded
  int iterations{0};
};

struct ParameterProfile {
  std::string name;
  bool ok{false};                // both sides computed (crossed or open)
  std::string message;           // why not, if !ok
  double ci95_low{0.0}, ci95_high{0.0};
  bool low_open{false}, high_open{false};  // no crossing on that side
  double covariance_low{0.0}, covariance_high{0.0};  // ParameterEstimate's ci95
  // max over sides |profile bound - covariance bound| / covariance half-width
  double disagreement{0.0};
  bool agrees{true};             // disagreement <= ProfileOptions::disagreement
  // (lowest cost on the path - C_min) / s^2: 0, or < 0 when the path found a
  // lower cost than the fit's (the interval is then about that minimum).
  double lowest{0.0};
  std::vector<ProfilePoint> points;  // by value, the estimate included (delta 0)
  long simulations{0};
  double wall_seconds{0.0};
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_PROFILE_H_
