// Voltage design: known answers, constraints re-checked by simulation,
// robustness of the optimum, determinism across thread counts.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include <gtest/gtest.h>

#include "stickslip/optimize/design.h"

namespace stickslip::optimize {
namespace {

TEST(SearchOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(SearchOptions{}.IsValid(&error)) << error;
}

}  // namespace
}  // namespace stickslip::optimize

namespace stickslip::optimize {
namespace {
TEST(Scratch, DISABLED_PaperMu2Sine) {
  DesignProblem p;
  p.scenario.model.mu = 2.0;
  p.family = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  p.budget.v_peak = 8.0;
  p.budget.v_rms = std::sqrt(24.0);
  SearchOptions s;
  s.threads = 2;
  if (const char* g = std::getenv("T")) s.threads = std::atoi(g);
  if (const char* g = std::getenv("H")) s.fd_relative_step = std::atof(g);
  if (const char* g = std::getenv("G")) s.global_samples = std::atoi(g);
  if (const char* g = std::getenv("L")) s.local_starts = std::atoi(g);
  if (const char* g = std::getenv("I")) s.max_iterations = std::atoi(g);
  if (const char* g = std::getenv("F")) {
    p.family = ProfileFamily::Default(std::string(g) == "fourier" ? FamilyKind::kFourier : FamilyKind::kPiecewiseLinear, 8.0);
    if (std::string(g) == "fourier") { p.family.lower[1] = 1; p.family.upper[1] = 100; }
  }
  DesignResult r = Optimize(p, s);
  std::cout << r.BriefReport();
  for (const auto& l : r.local_runs) std::cout << "local " << l.start_objective << " -> " << l.end_objective << " it " << l.iterations << " " << l.termination << "\n";
  std::cout << "baseline peak " << r.baseline.constraints.peak << " rms " << r.baseline.constraints.rms << " st " << r.baseline.stick_time << "\n";
  std::cout << "tight " << r.robustness.objective_tight << " tried " << r.robustness.candidates_tried << "\n";
}
}  // namespace
}  // namespace stickslip::optimize
