// Internal: CVODE (Adams, BDF) and ARKODE (explicit Runge-Kutta) behind the
// Integrator seam (integrator.h). N_Vector, SUNContext and the SUNDIALS
// callbacks stay inside the adapters (sundials_base.h, cvode.cc, arkode.cc).
#ifndef STICKSLIP_SRC_INTEGRATORS_SUNDIALS_H_
#define STICKSLIP_SRC_INTEGRATORS_SUNDIALS_H_

#include <memory>

#include "integrators/integrator.h"

namespace stickslip {
namespace internal {

// CVODE for Method::kCvodeAdams / kCvodeBdf: Newton iteration with a dense
// difference-quotient Jacobian. Capabilities: restart at voltage kinks.
std::unique_ptr<Integrator> MakeCvodeIntegrator(Method method, SystemCallbacks system);

// ARKODE's explicit Runge-Kutta stepper for Method::kArkodeVerner65,
// kArkodeDormandPrince54, kArkodeFehlberg78. Capabilities: re-step to a
// located root.
std::unique_ptr<Integrator> MakeArkodeIntegrator(Method method, SystemCallbacks system);

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_SUNDIALS_H_
