// stickslip/identify/multi_start.h — the starts of a multi-start fit: what
// each start reports, the outcome it hands back, and the runner that fits
// them.
//
// Contract: a start is a pure function of its index within one Fit() call
// (StartFitter); a StartRunner may fit the starts in any order, on any
// process, and Fit() combines the outcomes as if it had fitted them one
// after another (FitOptions::run_starts, fit_options.h). StartOutcome is
// plain data that survives a bit-exact round trip between processes.
#ifndef STICKSLIP_IDENTIFY_MULTI_START_H_
#define STICKSLIP_IDENTIFY_MULTI_START_H_

#include <functional>
#include <string>
#include <vector>

#include "stickslip/identify/method_choice.h"

namespace stickslip::identify {

// One growing-horizon stage of one start.
struct StageReport {
  double horizon{0.0};   // [s]
  int iterations{0};
  long simulations{0};
  double cost{0.0};      // final cost of the stage
  double wall_seconds{0.0};
};

struct StartReport {
  int index{0};
  bool from_initial_guess{false};
  std::vector<double> initial;  // per parameter, physical units
  bool ok{false};
  std::string message;          // why it failed, or Ceres' termination
  std::vector<double> estimate; // per parameter
  double cost{0.0};             // final cost at the full horizon
  int iterations{0};
  long simulations{0};
  double wall_seconds{0.0};
  std::vector<StageReport> stages;
  // FitOptions::method kAuto: the start stopped after a stage whose
  // estimate put the record beyond the predictability bound (`check`);
  // `estimate` is that stage's.
  bool unpredictable{false};
  MethodChoice check;
  // FitOptions::screen_starts: stopped after the screening stages (`cost`
  // and `estimate` are those of the last stage run).
  bool screened_out{false};
};

// One start of a multi-start fit as FitOptions::run_starts hands it back:
// the start's report and its estimate in the fitted coordinates z (ln theta
// in log space, theta / |theta_0| in linear space; fit.h), the exact
// doubles the fit continues from when this start is the best. Plain data:
// a runner may carry it between processes if every double arrives bit for
// bit (NaN and infinities included).
struct StartOutcome {
  StartReport report;        // report.index: the start's index
  std::vector<double> z;     // per fitted parameter, in FitReport::parameters' order
};

// Fits start `index` (0 <= index < n) through every horizon stage and
// returns its outcome. Within one Fit() call it is a pure function of the
// index: the same outcome whichever starts ran before it, on whichever
// process runs the same Fit() (same experiments and options).
using StartFitter = std::function<StartOutcome(int index)>;
// Runs the n starts of a fit: calls fit_one(i) for every i in [0, n), in
// any order (never two calls at once), and stores outcome i at
// (*outcomes)[i] (*outcomes holds n default outcomes on entry). Returns
// true when all n are stored. False: the outcomes are not here (a process
// that only computes starts for another one); Fit() then stops and returns
// ok == false, message "stopped: the starts' outcomes were not returned".
using StartRunner = std::function<bool(int n, const StartFitter& fit_one,
                                       std::vector<StartOutcome>* outcomes)>;

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_MULTI_START_H_
