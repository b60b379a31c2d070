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
  // Gauss-Legendre nodes and weights on [-1, 1]: 3 points, or 8.
  static const double kNode3 = std::sqrt(0.6);
  static const double kNodes3[3] = {-kNode3, 0.0, kNode3};
  static const double kWeights3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  static const double kNodes8[8] = {
      -0.9602898564975362316835609, -0.7966664774136267395915539, -0.525532409916328985817739,
      -0.1834346424956498049394761, 0.1834346424956498049394761,  0.525532409916328985817739,
      0.7966664774136267395915539,  0.9602898564975362316835609};
  static const double kWeights8[8] = {
      0.1012285362903762591525314, 0.222381034453374470544356, 0.3137066458778872873379622,
      0.3626837833783619829651504, 0.3626837833783619829651504, 0.3137066458778872873379622,
      0.222381034453374470544356,  0.1012285362903762591525314};
  const bool eight = integrator->QuadratureNodes() >= 8;
  const int n = eight ? 8 : 3;
  const double* nodes = eight ? kNodes8 : kNodes3;
  const double* weights = eight ? kWeights8 : kWeights3;
  const double span = integrator->QuadratureSpan();
  const double pieces = span < b - a ? std::ceil((b - a) / span) : 1.0;
  const double width = (b - a) / pieces;
  for (double i = 0.0; i < pieces; i += 1.0) {
    const double lo = a + i * width, hi = i + 1.0 < pieces ? lo + width : b;
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    for (int k = 0; k < n; ++k) {
      const double t = mid + half * nodes[k];
      double y[kStateSize] = {};
      integrator->Interpolate(t, y);
      AddPowers(flow, t, y, half * weights[k], e);
    }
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
