// stickslip/optimize/fisher.h — Fisher information of an experiment about the
// model parameters, for D-optimal voltage design.
//
// Measurement model (the same as identify/synthesize.h): samples at
// t_i = i / sample_rate, i = 0 .. floor(t_a sample_rate), of
//   current  y_c(t_i) = c(t_i; theta) + e_c,   e_c ~ N(0, sigma_current^2)  [A]
//   angle    y_a(t_i) = alpha(t_i; theta) + e_a, e_a ~ N(0, sigma_angle^2) [rad]
// with independent noise. In the fitted coordinates z = ln theta (each
// parameter > 0) the Fisher information is
//   F = sum_i sum_ch (1 / sigma_ch^2) (d y_ch(t_i) / dz)^T (d y_ch(t_i) / dz),
// and the predicted (Cramer-Rao) standard errors are SE(z_j) = sqrt((F^-1)_jj),
// i.e. relative standard errors of theta_j.
//
// Jacobian: central finite differences of the sampled trajectory (dense
// output at t_i, so the samples do not move with theta) in z, fixed step
// relative_step (theta_j exp(+-h)), by estimation::SampledJacobian
// (stickslip/estimation/sampled_jacobian.h), the one that identify's fits use.
//
// Chaos: over a long horizon d y / d z grows like exp(lambda t) in chaotic
// bands of mu; F then reflects integration noise more than information. Use
// a horizon of a few seconds or less (configs/design_dopt_sine.json uses
// 0.5 s).
#ifndef STICKSLIP_OPTIMIZE_FISHER_H_
#define STICKSLIP_OPTIMIZE_FISHER_H_

#include <string>
#include <vector>

#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::optimize {

struct FisherOptions {
  // Model parameters (names as in ModelParameterTable, each > 0 at the
  // scenario value), in log coordinates.
  std::vector<std::string> parameters{"mu", "b_m", "k_e"};
  double sample_rate{1000.0};    // [Hz], > 0
  double sigma_current{0.01};    // [A]; 0 = current not measured
  double sigma_angle{1e-3};      // [rad]; 0 = angle not measured
  // Central-difference step in ln theta. Truncation error ~h^2, integration
  // noise ~rtol / h: 1e-5 with rtol 1e-10 keeps both near 1e-5 relative
  // (the step identify/fit_options.h uses). Larger steps are not safe
  // (docs/design.md, "Search"): wide steps straddle the stick events whose
  // timing moves with theta, and a design then exploits them.
  double relative_step{1e-5};
  // Also compute F with relative_step / 10 and keep the one with the smaller
  // ln det. Step artefacts only ever add (spurious) information, so the
  // smaller of two steps a decade apart is the conservative estimate; a
  // design search cannot then climb on them. Doubles the cost.
  bool conservative{true};

  bool IsValid(std::string* error) const;
};

struct FisherResult {
  bool ok{false};
  std::string message{"not run"};
  std::vector<std::vector<double>> information;  // F, P x P, in z = ln theta
  double log_det{0.0};       // ln det F (-inf if singular)
  // sqrt(diag(F^-1)): standard errors of ln theta = relative SE of theta.
  std::vector<double> relative_std_errors;
  long samples{0};
  long simulations{0};
};

// The sample times t_i of the measurement model.
std::vector<double> FisherSampleTimes(double t_a, double sample_rate);

// 2 P simulations (sampled at the Fisher sample times); 4 P when
// conservative. With a pool the perturbed runs go in parallel on its
// simulators; with one simulator they run one after the other in the calling
// thread. The result is the same either way.
FisherResult FisherInformation(estimation::SimulatorPool& pool, const Scenario& scenario,
                               const SimulatorOptions& options,
                               const FisherOptions& fisher);
FisherResult FisherInformation(HybridSimulator& simulator, const Scenario& scenario,
                               const SimulatorOptions& options,
                               const FisherOptions& fisher);

}  // namespace stickslip::optimize

#endif  // STICKSLIP_OPTIMIZE_FISHER_H_
