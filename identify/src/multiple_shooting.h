// identify/src/multiple_shooting.h — the multiple-shooting fit
// (stickslip/identify/shooting.h) in stages, as fit_stages.h is for single
// shooting:
//   FitWithMultipleShooting  setup, starts, continuity solves, re-weighting,
//                            uncertainty, fitted traces (multiple_shooting.cc)
//   SolveShooting            one Ceres solve at one continuity weight
//   ReweightShooting         estimated noise levels -> RMS residuals
//                            (shooting_solve.cc)
//   ShootingUncertainty      standard errors through the window states
//                            (shooting_uncertainty.cc)
#ifndef STICKSLIP_IDENTIFY_SRC_MULTIPLE_SHOOTING_H_
#define STICKSLIP_IDENTIFY_SRC_MULTIPLE_SHOOTING_H_

#include <string>
#include <vector>

#include "shooting_problem.h"
#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/fit_report.h"

namespace stickslip::identify::internal {

struct ShootingSolve {
  bool ok{false};
  std::string message;      // why it failed
  std::string termination;  // Ceres' message
  double cost{0.0};         // Ceres' final cost (data, robustified, + continuity)
  int iterations{0};
};

// Solves at continuity weight kappa from *x (updated). `fixed`: a parameter
// held at its value in *x (profile likelihood), -1 none. `all_bounds` as
// SetSlotBounds.
ShootingSolve SolveShooting(ShootingProblem* problem, std::vector<double>* x, double kappa,
                            const FitOptions& options, bool final_stage, bool all_bounds,
                            int fixed, const FitProgress& where);

// The last stage solved once more from *x (updated) after its weights
// changed (outliers dropped, noise levels re-estimated): adds the
// iterations and the termination to *report; on failure *error is
// `what` + " failed: " + the solver's message.
bool ResolveLastStage(ShootingProblem* problem, std::vector<double>* x, double kappa,
                      const FitOptions& options, const std::string& what, FitReport* report,
                      std::string* error);

// Ceres' objective at x: 1/2 sum of the robustified squared data residuals
// plus 1/2 sum of the squared continuity residuals at kappa; *data_cost and
// *continuity_cost the two unrobustified parts (may be nullptr).
bool ShootingObjective(ShootingProblem* problem, const std::vector<double>& x, double kappa,
                       const FitOptions& options, double* objective, double* data_cost,
                       double* continuity_cost, std::string* error);

// Unweighted RMS [A] or [rad] of channel c (0 current, 1 angle) of
// experiment e over its windows, at the problem's last evaluation.
double ShootingChannelRms(const ShootingProblem& problem, int e, int c);

// As Reweight (fit_stages.h) for multiple shooting, at the last weight.
bool ReweightShooting(ShootingProblem* problem, const FitOptions& options, double kappa,
                      std::vector<double>* x, FitReport* report, std::string* error);

// Covariance of the parameters with the window states eliminated (Schur
// complement of the normal matrix), identifiability, and the window
// consistency check (first half of the windows against all); fills what
// ComputeUncertainty does, plus cost and residual_variance.
bool ShootingUncertainty(ShootingProblem* problem, const std::vector<double>& x, double kappa,
                         const FitOptions& options, FitReport* report, std::string* error);

// dx/dz_k of the linearised fit at x with z_k moved (every other
// coordinate re-optimised): column k of the inverse normal matrix over its
// k-th entry. Uses the Jacobian of the last evaluation at x.
std::vector<double> ShootingProfileDirection(const ShootingProblem& problem,
                                             const std::vector<double>& x, double kappa, int k);

// The multiple-shooting fit of prepared experiments and slots (Fit() after
// ResolveSlots). False with *error if it cannot run or every start fails.
bool FitWithMultipleShooting(const std::vector<Experiment>& experiments,
                             std::vector<ExperimentData> data, std::vector<Slot> slots,
                             const FitOptions& options, FitReport* report, std::string* error);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_MULTIPLE_SHOOTING_H_
