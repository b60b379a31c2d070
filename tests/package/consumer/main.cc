// Consumer of the installed stickslip::sim: the upper friction threshold of
// the paper's set-up in closed form (docs/checks.md, "Upper threshold").
//
// Started at alpha = pi/2, omega = 0, c = v0/r, the system stays in stick for
// the whole horizon iff k_e max_t c(t) <= mu m g d, with c the solution of
// l c' + r c = v0 + v1 sin(w t). Its maximum is the periodic part's,
// v0/r + v1/sqrt(r^2 + (l w)^2) (the transient is ~e^-88 by the first peak),
// so mu_upper = k_e (v0/r + v1/sqrt(r^2 + (l w)^2)) / (m g d) = 2.8314.
// Just above it the 30 s run sticks for exactly t_a; just below it leaves
// stick where k_e c(t) first reaches mu m g d. Exit code 0 = all hold.
#include <cmath>
#include <cstdio>

#include "stickslip/hybrid_simulator.h"

namespace {

int failures = 0;

void Check(bool ok, const char* what, double value) {
  std::printf("%s %s: %.17g\n", ok ? "ok  " : "FAIL", what, value);
  if (!ok) ++failures;
}

// k_e c(t) - mu m g d in stick from c(0) = v0/r: periodic part plus the
// transient that makes c(0) = v0/r.
double TorqueExcess(const stickslip::Scenario& s, double t) {
  const stickslip::ModelParameters& p = s.model;
  const stickslip::VoltageProfile& v = s.voltage;
  const double w = v.omega_v, z2 = p.r * p.r + p.l * p.l * w * w;
  const double periodic = v.v0 / p.r + v.v1 * (p.r * std::sin(w * t) - p.l * w * std::cos(w * t)) / z2;
  const double transient = v.v1 * p.l * w / z2 * std::exp(-p.r / p.l * t);
  return p.k_e * (periodic + transient) - p.mu * p.m * p.g * p.d;
}

}  // namespace

int main() {
  stickslip::Scenario s;  // the paper's set-up: 4 + 4 sin(30 t) V, t_a = 30 s
  const stickslip::ModelParameters& p = s.model;
  const stickslip::VoltageProfile& v = s.voltage;
  const double mu_upper =
      p.k_e * (v.v0 / p.r + v.v1 / std::hypot(p.r, p.l * v.omega_v)) / (p.m * p.g * p.d);
  Check(std::fabs(mu_upper - 2.8314) < 1e-4, "mu_upper", mu_upper);

  s.model.mu = mu_upper * (1 + 1e-6);
  const stickslip::SimulationResult above = stickslip::Simulate(s);
  Check(above.ok, "run above mu_upper is ok", above.ok);
  // One episode [0, t_a]: its length is t_a - 0, exactly.
  Check(above.stick_time == s.t_a, "stick time just above mu_upper == t_a", above.stick_time);

  s.model.mu = mu_upper * (1 - 1e-4);
  const stickslip::SimulationResult below = stickslip::Simulate(s);
  Check(below.ok, "run below mu_upper is ok", below.ok);
  Check(below.stick_time < s.t_a, "stick time just below mu_upper < t_a", below.stick_time);
  // The first exit: bisection on [0, first peak of the periodic part], where
  // TorqueExcess goes from < 0 (c(0) = v0/r) to > 0 (c = its maximum).
  double lo = 0.0;
  double hi = (M_PI / 2 + std::atan(p.l * v.omega_v / p.r)) / v.omega_v;
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (TorqueExcess(s, mid) < 0 ? lo : hi) = mid;
  }
  const double exit = below.stick_episodes.empty() ? -1.0 : below.stick_episodes[0].end;
  // The simulator locates the exit on the closed-form stick current to a few
  // ulp; k_e c crosses F at ~0.4 N m/s there, so an error of 1e-12 N m in the
  // torque is ~3e-12 s. 1e-9 s allows for that and is far below what a wrong
  // capacity, guard or reset moves the exit by (>= 1e-5 s).
  Check(std::fabs(exit - 0.5 * (lo + hi)) < 1e-9, "first stick exit [s] at the closed-form root",
        exit);
  return failures == 0 ? 0 : 1;
}
