#include "energy_ledger.h"

#include <algorithm>
#include <cmath>

namespace stickslip {
namespace internal {

void AddPowers(const Flow& f, double t, const double* y, double weight, EnergyLedger* e) {
  const double v = f.Voltage(t);
  const double c = y[kCurrent];
  e->input += weight * v * c;
  e->resistive += weight * f.r * c * c;
  if (f.mode == Mode::kStick) return;
  const double w = y[kOmega];
  e->damping += weight * f.b_m * w * w;
  const double s = std::sin(y[kAlpha]);
  e->friction += weight * f.sigma * f.mu_k * f.mgd * std::fabs(s) * w;
  if (!f.extra_terms) return;
  e->friction += weight * f.StribeckTorque(std::fabs(s), w) * w;
  e->viscous_cart += weight * f.ViscousCartTorque(s, w) * w;
}

void AddStepIntegrals(const Flow& flow, Integrator* integrator, double a, double b,
                      EnergyLedger* e) {
  if (!(b > a)) return;
  static const double kNode = std::sqrt(0.6);  // nodes 0, +-sqrt(3/5) on [-1, 1]
  static const double kNodes[3] = {-kNode, 0.0, kNode};
  static const double kWeights[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int k = 0; k < 3; ++k) {
    const double t = mid + half * kNodes[k];
    double y[kStateSize] = {};
    integrator->Interpolate(t, y);
    AddPowers(flow, t, y, half * kWeights[k], e);
  }
}

void CloseLedger(const ModelParameters& p, const double* y0, const double* y, EnergyLedger* e) {
  e->delta_kinetic = 0.5 * Inertia(p, y[kAlpha]) * y[kOmega] * y[kOmega] -
                     0.5 * Inertia(p, y0[kAlpha]) * y0[kOmega] * y0[kOmega];
  e->delta_magnetic = 0.5 * p.l * (y[kCurrent] * y[kCurrent] - y0[kCurrent] * y0[kCurrent]);
  e->residual = e->input - (e->resistive + e->damping + e->friction + e->viscous_cart +
                            e->delta_kinetic + e->delta_magnetic);
  e->relative_residual = std::fabs(e->residual) / std::max(std::fabs(e->input), 1e-300);
}

}  // namespace internal
}  // namespace stickslip
