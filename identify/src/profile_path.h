// identify/src/profile_path.h — the profile-likelihood path
// (stickslip/identify/profile.h) for either fit method: the method supplies
// the re-optimisation with one coordinate held.
#ifndef STICKSLIP_IDENTIFY_SRC_PROFILE_PATH_H_
#define STICKSLIP_IDENTIFY_SRC_PROFILE_PATH_H_

#include <functional>
#include <string>
#include <vector>

#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

struct ProfileRefit {
  // Re-optimises every coordinate of *x but k (held at (*x)[k]), starting
  // from *x, which it updates; *objective the minimised cost (as the fit's).
  std::function<bool(int k, std::vector<double>* x, double* objective, int* iterations,
                     std::string* error)>
      refit;
  std::function<long()> simulations;  // simulations so far
  // Optional: dx/dz_k along the profile as the linearisation predicts it
  // (the column k of the inverse normal matrix over its k-th entry), for
  // the first warm start of each side; empty = start from the estimate.
  std::function<std::vector<double>(int k)> direction;
};

// Profiles options.profile.parameters (names of report->parameters, which
// must be filled, with residual_variance) from the estimate x_hat (its
// first slots.size() coordinates are z) of cost objective_hat: appends to
// report->profiles, adds warnings (open sides, disagreement with the
// covariance interval, a lower cost found) and the simulations run.
void ProfileParameters(const ProfileRefit& refit, const std::vector<Slot>& slots,
                       const std::vector<double>& x_hat, double objective_hat,
                       const FitOptions& options, FitReport* report);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_PROFILE_PATH_H_
