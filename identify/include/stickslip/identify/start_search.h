// stickslip/identify/start_search.h — finding the basin when the initial
// guess puts the model in another regime than the data (part of FitOptions
// and FitReport, fit_options.h and fit_report.h).
//
// A guess of mu above the breakaway threshold leaves the rig at rest for
// the whole record: every trace is the stick current, the Jacobian column
// of mu is zero, and a local fit returns the guess as "not identifiable". A
// guess that sticks where the data slip (or the reverse) over most of the
// record is hardly better. So before the first start the fit simulates the
// guess once (single shooting from the scenario's initial state) and
// compares its motion with the data's: a sample "moves" when it is not in a
// stuck run of the angle (shooting.h: constant within the noise for 10 ms),
// the data's and the simulated angle's alike (a slow slip within the noise
// is stuck in both). If the guess never moves while the data do, or the two
// disagree on more than `mismatch` of the samples, the search runs:
//
//   candidates: for each fitted model parameter in turn, `scan_points`
//   values log-spaced over [guess / scan_factor, guess x scan_factor]
//   (within its bounds; linear-space parameters with guess 0 over their
//   bounds), the others at the best so far;
//   score: the short-window cost, 1/2 sum of squared weighted residuals of
//   windows of `window` s started from the data's states (shooting.h), no
//   continuity: where the model's local dynamics match the data it is
//   small whatever the regime at t = 0 or the chaos over the record;
//   pre-fit: from the best candidate, the parameters and the windows'
//   states are fitted on those short windows (Levenberg-Marquardt,
//   continuity weight 1, loose tolerances): the scan lands within a few
//   percent, the pre-fit within the basin of the fit's own windows;
//   result: the pre-fit's parameters replace the initial guess (the first
//   start), recorded in FitReport::start_search with a note. The scan and
//   the pre-fit see the first 4 s of each record.
//
// The angle channel is needed (the motion pattern and the window states);
// without it the search is not run.
#ifndef STICKSLIP_IDENTIFY_START_SEARCH_H_
#define STICKSLIP_IDENTIFY_START_SEARCH_H_

#include <string>
#include <vector>

namespace stickslip::identify {

struct StartSearchOptions {
  bool enabled{true};
  // Fraction of samples, in (0, 1]: between what guesses 10% off and 40%
  // off disagree on (docs/identification.md, "The start search's trigger").
  double mismatch{0.2};
  int scan_points{16};      // per parameter, >= 2
  double scan_factor{4.0};  // > 1
  double window{0.25};      // [s], > 0

  bool IsValid(std::string* error) const;
};

struct StartSearchReport {
  bool checked{false};    // the guess was simulated and compared
  bool triggered{false};  // the search ran
  std::string reason;     // why it ran (or why it was not checked)
  double data_moving{0.0};     // fraction of samples moving in the data
  double guess_moving{0.0};    // ... in the simulation at the guess
  double mismatch{0.0};        // fraction of samples where they differ
  int candidates{0};
  long simulations{0};
  std::vector<std::string> names;  // fitted parameters, in order
  std::vector<double> guess;       // the initial guess (physical)
  std::vector<double> chosen;      // the start it chose
  int prefit_iterations{0};        // of the short-window pre-fit
  double cost_at_guess{0.0};       // short-window cost, states from the data
  double cost_at_chosen{0.0};      // the same at the chosen start
  double wall_seconds{0.0};
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_START_SEARCH_H_
