// D-optimal design end to end: the designed voltage, used in identify's
// synthesize + fit with the same noise as the design assumed, gives smaller
// standard errors on mu, b_m and k_e than the paper's sine.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/synthesize.h"
#include "dopt_problem.h"
#include "stickslip/optimize/design.h"

namespace stickslip::optimize {
namespace {

// Synthesises t_a at 1 kHz (sigma 10 mA, 1 mrad, seed 1) with voltage `v`
// and fits mu, b_m, k_e from the true values; returns the fit.
identify::FitReport SynthesizeAndFit(const Scenario& truth, const VoltageProfile& v) {
  Scenario sc = truth;
  sc.voltage = v;
  identify::SynthesisOptions syn;
  syn.sample_rate = 1000.0;
  syn.sigma_current = 0.01;
  syn.sigma_angle = 1e-3;
  syn.seed = 1;
  const identify::SynthesisResult data = identify::Synthesize(sc, SimulatorOptions{}, syn);
  EXPECT_TRUE(data.ok) << data.message;
  identify::Experiment e;
  e.scenario = sc;
  e.trace = data.trace;
  e.sigma_current = syn.sigma_current;
  e.sigma_angle = syn.sigma_angle;
  identify::FitOptions fit;
  fit.threads = 2;
  // The design's Fisher information is that of mu, b_m, k_e alone, and the
  // trace has no sensor effect: the fit's default nuisance parameters
  // (offsets, gain, delay) are left out so that the SEs compare like for like.
  fit.sensor_parameters = false;
  return identify::Fit({e}, fit);
}

// The problem of configs/design_dopt_sine.json: mu = 2.0, where the paper's
// sine sticks about a third of the time and so tells little about b_m, over
// a 0.5 s experiment (short enough that the trajectory depends smoothly on
// the parameters: see optimize/fisher.h), V_peak = 8 V, V_rms = sqrt(24) V.
// Over 0.5 s the paper's sine itself has an RMS of 5.29 V, so the designed
// voltage wins with less than the baseline's power. One synthetic trace per
// voltage (same seed, same noise). A fitted standard error is itself an
// estimate: s^2 from ~1000 residuals per channel scatters by ~1/sqrt(2N), a
// few per cent, and J is taken at the estimate, which is within ~1e-4 of
// the truth. The predicted gains (x1.6 on mu, x2.5 on b_m, x1.4 on k_e, from
// optimize/fisher.h at the truth) are far larger than that; measured with
// seed 1 the fits give x1.60, x2.49, x1.36.
TEST(DOptimalEndToEnd, DesignedVoltageFitsWithSmallerStandardErrorsThanThePaperSine) {
  const DesignProblem p = testing::DOptimalMu2Problem();
  const SearchOptions s = testing::DOptimalMu2Search();
  const DesignResult design = Optimize(p, s);
  ASSERT_TRUE(design.ok) << design.message;
  std::cout << design.BriefReport() << "predicted SE designed " << design.best.relative_std_errors[0] << " " << design.best.relative_std_errors[1] << " " << design.best.relative_std_errors[2] << " baseline " << design.baseline.relative_std_errors[0] << " " << design.baseline.relative_std_errors[1] << " " << design.baseline.relative_std_errors[2] << " step change " << design.robustness.step_change << "\n";

  const identify::FitReport paper = SynthesizeAndFit(p.scenario, p.scenario.voltage);
  const identify::FitReport designed = SynthesizeAndFit(p.scenario, design.profile);
  ASSERT_TRUE(paper.ok) << paper.message;
  ASSERT_TRUE(designed.ok) << designed.message;
  std::cout << "fit with the designed voltage:\n" << designed.BriefReport()
            << "fit with the paper's sine:\n" << paper.BriefReport();
  ASSERT_EQ(paper.parameters.size(), 3u);
  ASSERT_EQ(designed.parameters.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(designed.parameters[i].name);
    EXPECT_EQ(designed.parameters[i].name, paper.parameters[i].name);
    EXPECT_LT(designed.parameters[i].std_error, paper.parameters[i].std_error)
        << "designed:\n" << designed.BriefReport() << "paper:\n" << paper.BriefReport();
  }
}

}  // namespace
}  // namespace stickslip::optimize
