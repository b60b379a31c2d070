// stickslip/identify/compare.h — fitting several candidate models to the
// same data and choosing among them.
//
// Each candidate is the base fit (FitOptions) with terms added to the
// fitted parameters (a friction term such as mu_static, a sensor term) or
// removed from the automatic nuisance parameters (fixed at the
// experiment's value). Every candidate is fitted with Fit(); they are
// ranked by
//   log L = sum over channels of  -chi^2 / 2                (stated sigma)
//                               or -(n / 2) ln sigma_hat^2 (estimated sigma)
// (Gaussian log-likelihood up to a constant shared by all candidates; n
// the channel's effective samples, a run of identical encoder readings
// counted once), AIC = 2k - 2 log L and BIC = k ln N - 2 log L with k the
// fitted parameters and N the effective samples of all channels. The
// candidate with the lowest BIC is chosen; for every pair in which one
// candidate's fitted set contains the other's, the likelihood-ratio
// statistic 2 (log L_rich - log L_simple) is tested against chi^2 with the
// difference in k as degrees of freedom.
#ifndef STICKSLIP_IDENTIFY_COMPARE_H_
#define STICKSLIP_IDENTIFY_COMPARE_H_

#include <string>
#include <vector>

#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"

namespace stickslip::identify {

struct Candidate {
  std::string name;                 // for reports; not empty, unique
  std::vector<std::string> add;     // terms fitted besides the base list
  std::vector<std::string> remove;  // automatic nuisance terms not fitted
};

// Whether `term` may be added or removed: a model parameter name
// (ModelParameterTable, e.g. mu_static, c_v, v_stribeck; a friction field's
// mu_K and mu_static_K, FindParameterInfo), a sensor name (SensorParameterNames) or an
// initial-state name (alpha0, omega0, c0).
bool IsCandidateTerm(const std::string& term);

struct CandidateResult {
  Candidate candidate;
  FitReport report;
  int parameters{0};          // k
  double log_likelihood{0.0};
  double aic{0.0}, bic{0.0};
};

// Likelihood-ratio test of a candidate against one nested in it.
struct LikelihoodRatio {
  int simpler{0}, richer{0};  // indices into Comparison::candidates
  double statistic{0.0};      // 2 (log L_richer - log L_simpler)
  int dof{0};                 // k_richer - k_simpler
  double p_value{1.0};
};

struct Comparison {
  bool ok{false};               // at least one candidate fitted
  std::string message{"not run"};
  std::vector<CandidateResult> candidates;
  std::vector<LikelihoodRatio> tests;
  int chosen{-1};               // lowest BIC among the fitted candidates
  std::string reason;           // why, in one or two sentences
  double wall_seconds{0.0};
};

// Fits every candidate (at least one; names unique; terms IsCandidateTerm)
// with `base` plus its terms. Bad candidates give ok == false and a
// message naming the candidate and the term.
//
// The candidates are fitted side by side on base.threads threads (0 = one
// per processor), each fit on its share of them and from the guesses of
// `base` and the experiments; the numbers do not depend on the thread count
// or on the candidates' order.
Comparison CompareModels(const std::vector<Experiment>& experiments, const FitOptions& base,
                         const std::vector<Candidate>& candidates);

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_COMPARE_H_
