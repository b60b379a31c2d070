// Consumer of the installed stickslip::identify and stickslip::optimize: one
// small fit (Ceres and OpenMP inside identify) and one voltage measurement.
//   * Fit: a noise-free 0.3 s trace synthesized at mu = 1 is fitted for mu
//     alone from the guess 1.2; the fit must recover the truth.
//   * MeasureVoltage: 4 + 4 sin(30 t) V over 10 whole periods has
//     RMS sqrt(v0^2 + v1^2 / 2) = sqrt(24) V and peak v0 + v1 = 8 V.
// Exit code 0 = both hold.
#include <cmath>
#include <cstdio>
#include <vector>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/synthesize.h"
#include "stickslip/optimize/budget.h"

int main() {
  int failures = 0;
  auto check = [&failures](bool ok, const char* what, double value) {
    std::printf("%s %s: %.17g\n", ok ? "ok  " : "FAIL", what, value);
    if (!ok) ++failures;
  };

  stickslip::Scenario truth;  // the paper's set-up at mu = 1
  truth.t_a = 0.3;
  stickslip::identify::SynthesisOptions rec;
  rec.sample_rate = 500.0;
  const stickslip::identify::SynthesisResult data =
      stickslip::identify::Synthesize(truth, {}, rec);
  check(data.ok, "synthesize", data.ok);

  stickslip::identify::Experiment e;
  e.scenario = truth;
  e.trace = data.trace;
  e.sigma_current = 0.05;  // given weights: noise-free data have no noise to estimate
  e.sigma_angle = 2e-3;
  stickslip::identify::FitOptions fit;
  stickslip::identify::FitParameter mu;
  mu.name = "mu";
  mu.initial = 1.2;
  fit.parameters = {mu};
  const stickslip::identify::FitReport report = stickslip::identify::Fit({e}, fit);
  const double estimate = report.parameters.empty() ? -1.0 : report.parameters[0].estimate;
  // Noise-free data made with the same simulator: the minimum is the truth up
  // to the fit's tolerances (parameter_tolerance 1e-9 relative); 1e-6 is far
  // inside the 0.2 the guess starts off and outside any rounding.
  check(report.ok && std::fabs(estimate - 1.0) < 1e-6, "fitted mu (truth 1)", estimate);

  const stickslip::optimize::VoltageMeasures m = stickslip::optimize::MeasureVoltage(
      stickslip::VoltageProfile::Sine(4.0, 4.0, 30.0), 10 * 2 * M_PI / 30.0);
  // budget.h: RMS by Gauss-Legendre to < 1e-12 relative, peak exact to rounding.
  check(std::fabs(m.rms - std::sqrt(24.0)) < 1e-9, "RMS [V] (sqrt 24)", m.rms);
  check(std::fabs(m.peak - 8.0) < 1e-9, "peak [V] (8)", m.peak);
  return failures == 0 ? 0 : 1;
}
