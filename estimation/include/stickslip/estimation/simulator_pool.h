// stickslip/estimation/simulator_pool.h — the simulator pool under the
// estimation layer's name.
//
// The pool is libsim's (stickslip/simulator_pool.h: one HybridSimulator per
// thread and a parallel loop over them); fits, designs and the
// sampled-trajectory Jacobian take it as estimation::SimulatorPool.
#ifndef STICKSLIP_ESTIMATION_SIMULATOR_POOL_H_
#define STICKSLIP_ESTIMATION_SIMULATOR_POOL_H_

#include "stickslip/simulator_pool.h"

namespace stickslip::estimation {

using stickslip::SimulatorPool;

}  // namespace stickslip::estimation

#endif  // STICKSLIP_ESTIMATION_SIMULATOR_POOL_H_
