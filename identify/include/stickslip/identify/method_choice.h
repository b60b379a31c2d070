// stickslip/identify/method_choice.h — how a fit chose between single and
// multiple shooting, and single shooting's predictability check.
//
// Contract: MethodChoice is the record of that decision, reported per start
// (StartReport::check, multi_start.h) and per fit (FitReport::method_choice,
// fit_report.h); the bound it is checked against is
// FitOptions::max_growth (fit_options.h).
#ifndef STICKSLIP_IDENTIFY_METHOD_CHOICE_H_
#define STICKSLIP_IDENTIFY_METHOD_CHOICE_H_

#include <string>

#include "stickslip/identify/shooting.h"

namespace stickslip::identify {

// How the method was chosen (FitOptions::method kAuto), and the
// predictability check of single shooting.
//
// A record is predictable for single shooting when a perturbation of the
// simulated trajectory grows at most e^max_growth-fold over it: growth
// Lambda = lambda T, lambda the finite-time Lyapunov exponent of the
// simulation over the record from its start (stickslip/sensitivity.h,
// EstimateLyapunov with no transient: a chaotic transient counts), T the
// record's length; the largest over the experiments. kAuto fits by single
// shooting and checks Lambda at the estimate of every growing-horizon
// stage of at least 0.25 s, and at the final estimate (with the
// stage-consistency test of the SEs): once beyond the bound, the fit is
// redone by multiple shooting from the estimate checked. An inadequate
// single-shooting fit of a record with Lambda > 1 (perturbations grow:
// the cost ripples) is redone by multiple shooting from the guess. A forced single shooting whose
// estimate is beyond it keeps its estimate but reports its parameters
// "poor", identifiable and adequate false, and a warning with the remedy.
struct MethodChoice {
  FitMethod requested{FitMethod::kAuto};
  bool checked{false};            // Lambda was estimated
  double lyapunov_exponent{0.0};  // lambda [1/s] of the experiment with the largest growth
  double growth{0.0};             // Lambda = lambda T there
  double record_length{0.0};      // T [s] there
  // Where the check was made: "stage" (a single-shooting stage's estimate,
  // fitted to the first `horizon` seconds) or "estimate" (the final one).
  std::string at;
  double horizon{0.0};            // [s] of data behind the checked estimate
  std::string reason;             // one line: what was chosen and why
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_METHOD_CHOICE_H_
