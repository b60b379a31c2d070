// Internal: the energy ledger (trajectory.h EnergyLedger), integrated beside
// the solver by Gauss-Legendre quadrature of the powers on the continuous
// output of every step: the ledger is not part of the state, so tracking it
// never changes the steps (or the numbers) of a run.
//
// Powers in the flow's mode: input v c, resistive r c^2, and in slip the
// damping b_m omega^2, the friction sigma mu_k m g d |sin alpha| omega
// (|sin alpha| itself, also where the integrator splits half turns; mu_k
// the location's coefficient, with Stribeck's term at the cart's speed) and
// the viscous cart friction c_v xdot^2 = c_v d^2 sin^2(alpha) omega^2.
#ifndef STICKSLIP_SRC_ENERGY_LEDGER_H_
#define STICKSLIP_SRC_ENERGY_LEDGER_H_

#include "flow.h"
#include "integrators/integrator.h"
#include "stickslip/model.h"
#include "stickslip/trajectory.h"

namespace stickslip {
namespace internal {

// Adds weight * (each power at (t, y)) [J if weight is in s] to *e.
void AddPowers(const Flow& flow, double t, const double* y, double weight, EnergyLedger* e);

// Adds the integrals over [a, b], inside the integrator's last step, by
// 3-point Gauss-Legendre quadrature on its continuous output.
void AddStepIntegrals(const Flow& flow, Integrator* integrator, double a, double b,
                      EnergyLedger* e);

// Closes the balance of a run of the model p from state y_start to y_end:
// the changes of kinetic and magnetic energy and the residual.
void CloseLedger(const ModelParameters& p, const double* y_start, const double* y_end,
                 EnergyLedger* e);

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_ENERGY_LEDGER_H_
