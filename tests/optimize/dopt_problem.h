// The D-optimal design problem shared by design_test.cc (predicted standard
// errors) and dopt_identify_test.cc (fitted, through identify): the paper's
// set-up at mu = 2.0 over 0.5 s, 1 kHz current and angle, sigma_c = 10 mA,
// sigma_a = 1 mrad, sine family, V_peak = 8 V, V_rms = sqrt(24) V.
#ifndef STICKSLIP_TESTS_OPTIMIZE_DOPT_PROBLEM_H_
#define STICKSLIP_TESTS_OPTIMIZE_DOPT_PROBLEM_H_

#include <cmath>

#include "stickslip/optimize/design.h"

namespace stickslip::optimize::testing {

inline DesignProblem DOptimalMu2Problem() {
  DesignProblem p;
  p.scenario.model.mu = 2.0;
  p.scenario.t_a = 0.5;
  p.objective = ObjectiveKind::kDOptimal;
  p.fisher.sample_rate = 1000.0;
  p.fisher.sigma_current = 0.01;
  p.fisher.sigma_angle = 1e-3;
  p.family = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  p.budget.v_peak = 8.0;
  p.budget.v_rms = std::sqrt(24.0);
  return p;
}

inline SearchOptions DOptimalMu2Search() {
  SearchOptions s;
  s.global_samples = 32;
  s.local_starts = 2;
  s.max_iterations = 6;
  s.max_evaluations = 150;
  s.threads = 2;
  return s;
}

}  // namespace stickslip::optimize::testing

#endif  // STICKSLIP_TESTS_OPTIMIZE_DOPT_PROBLEM_H_
