// stickslip/identify/shooting.h — multiple shooting (Bock's method) for
// long and chaotic records: options and report (part of FitOptions and
// FitReport, fit_options.h and fit_report.h).
//
// The record is cut into windows [t_w, t_{w+1}]. Each window starts from
// its own state s_w = (alpha_w, omega_w, c_w), fitted along with the model
// parameters theta, and is simulated only over its own span, so no
// simulation is longer than one window however long or chaotic the record:
//
//   minimise 1/2 sum_w sum_{i in w} rho(r_i(theta, s_w)^2)
//          + 1/2 sum_w |(x_w(t_{w+1}; theta, s_w) - s_{w+1}) / (kappa S)|^2
//
// r_i the weighted data residuals of the samples of window w (as in single
// shooting), x_w(t_{w+1}) the state window w ends in, S = diag(s_alpha,
// s_omega, s_c) the state scales (the angle noise sd, that sd over 10 ms,
// the current noise sd) and kappa the continuity weight. Continuity is a
// weighted residual whose weight grows over a few solves (kappa = 1, 0.1,
// 0.01 by default): at kappa = 1 a continuity defect of one noise sd costs
// as much as one sample's residual, so the windows are nearly independent
// short fits that every start reaches easily; each later solve starts from
// the previous one, and at kappa = 0.01 the windows join into one
// trajectory to 1% of the noise, well below what a window's data resolve of
// its start (sd / sqrt(samples)): the last solve is the single-trajectory
// fit (the model shadowing the record), reached without the ripples of the
// single-shooting cost.
//
// A window that starts inside a stick episode of the data (angle constant
// within 6 sd of its noise over at least 10 ms around its start; the sd the
// data's own, at most the stated one) has omega_w = 0 fixed: its state is
// (alpha_w, c_w), and the simulator decides stick or slip at omega = 0 as
// usual. Boundaries are moved (by up to a third of a
// window) into stick episodes, where the state is the frozen angle (the
// mean of the run, well determined) and a current that relaxes within
// l/r = 0.6 ms, or else to the fastest slip nearby, where the direction of
// motion is not in doubt. Initial states come from the data: the stick
// run's mean angle; a local quadratic fit of the angle (value and slope)
// over +-10 samples; a local quadratic of the current over +-3 samples. A
// channel that is not recorded is taken from the simulation at the start
// point.
//
// Window length. Given, or automatic: ln(window_growth) / lambda, lambda
// the largest Lyapunov exponent of the model at the start point
// (stickslip/sensitivity.h), i.e. a perturbation grows by window_growth
// over one window; clamped to [min_window, max_window] and to the record.
// (lambda = 3.5 /s at mu = 2.5 in the paper's set-up gives 0.66 s; 1.16 /s
// at mu = 0.6 gives 1.98 s.)
//
// Sparsity. Window w's residuals depend on theta and s_w only, the
// continuity of w on theta, s_w and s_{w+1}: one Ceres residual block each,
// solved with sparse normal Cholesky (the normal matrix is block-tridiagonal
// with a border of P columns). Its finite-difference Jacobian perturbs
// theta (in every window) and s_w (in window w): (2 P + 2 dim s) runs of
// one window each per window, i.e. (2 P + 6) record-lengths of simulation
// for every Jacobian, all in parallel.
//
// Uncertainty. The covariance of theta is s^2 times the theta-block of the
// inverse normal matrix over theta and every window state (the Schur
// complement eliminates the states), s^2 = 2 cost / (N + N_c - P - S) with
// N_c continuity residuals and S window-state coordinates. The window
// consistency check repeats this with the first half of the windows: where
// the information does not grow like the data (SE ratio beyond
// stage_consistency sqrt(N / N_half)), the SEs are not trustworthy.
#ifndef STICKSLIP_IDENTIFY_SHOOTING_H_
#define STICKSLIP_IDENTIFY_SHOOTING_H_

#include <string>
#include <vector>

namespace stickslip::identify {

enum class FitMethod {
  kAuto,              // chosen from the record and the model (method_choice.h)
  kSingleShooting,    // one simulation per experiment from t = 0, growing horizon
  kMultipleShooting,  // windows with fitted start states (this header)
};
const char* FitMethodName(FitMethod m);  // "auto", "single_shooting", "multiple_shooting"

struct MultipleShootingOptions {
  // Window length [s], > 0; 0 = automatic (see above).
  double window{0.0};
  // Automatic length: growth of a perturbation over one window (> 1), and
  // the clamp [s] (0 < min_window <= max_window).
  double window_growth{10.0};
  double min_window{0.2};
  double max_window{2.0};
  // Continuity weights kappa, one solve each, in order (each > 0; the last is
  // the final fit). In units of the state scales (see above).
  std::vector<double> continuity{1.0, 0.1, 0.01};
  // Shortest stick run [s] of the data a window may start in (stick
  // detection, see above), > 0.
  double stick_min_duration{0.01};
  // Step calibration of the finite differences (as FitOptions::step_target,
  // which single shooting uses), in (0, 0.1). Smaller than single
  // shooting's: at the last continuity weight the cost is a narrow valley
  // (continuity stiff, the parameters and states moving together along it),
  // and the gradient along the valley is a difference of large Jacobian
  // entries, which a larger step blurs (docs/identification.md, "Long and
  // chaotic records").
  double step_target{1e-5};

  bool IsValid(std::string* error) const;
};

// One window of the fit, at the estimate.
struct WindowReport {
  int experiment{0};
  double t_start{0.0}, t_end{0.0};  // [s]
  long samples{0};                  // residual samples (t_start <= t < t_end)
  bool stick_start{false};          // omega0 = 0 fixed
  // Start state: fitted, and as initialised from the data.
  double alpha{0.0}, omega{0.0}, c{0.0};
  double alpha_data{0.0}, omega_data{0.0}, c_data{0.0};
  double cost{0.0};  // 1/2 sum of its squared weighted data residuals
  // End state minus the next window's start, in units of the state scales
  // (alpha, omega, c); 0 for an experiment's last window.
  double defect[3]{0.0, 0.0, 0.0};
};

// One continuity solve of the best start.
struct ShootingStage {
  double continuity{0.0};   // kappa
  int windows{0};           // windows of the solve
  int iterations{0};
  long simulations{0};
  double cost{0.0};         // final cost, data + continuity
  double continuity_cost{0.0};
  double wall_seconds{0.0};
};

struct ShootingReport {
  double window{0.0};             // nominal window length used [s]
  bool window_automatic{false};
  double lyapunov_exponent{0.0};  // [1/s] at the start point, automatic windows
  bool lyapunov_estimated{false};
  int windows{0};                 // all experiments
  double state_scale[3]{0.0, 0.0, 0.0};  // s_alpha [rad], s_omega [rad/s], s_c [A], experiment 0
  double max_defect{0.0};         // largest |defect| at the estimate (scaled units)
  std::vector<ShootingStage> stages;
  std::vector<WindowReport> window_list;
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_SHOOTING_H_
