// stickslip/simulator_pool.h — one HybridSimulator per thread, and a parallel
// loop that hands each task the simulator of the thread running it.
//
// A HybridSimulator keeps its integrator memory between runs (re-initialised
// at every run), so code that runs thousands of simulations (a sweep, an
// ensemble, a fit, a design search) keeps one per thread instead of creating
// one per run. The results of a run do not depend on which simulator ran it,
// so a loop whose tasks each write only their own output gives the same
// numbers for any thread count. The one pool of the project: libsim's sweeps
// and the estimation layer (stickslip/estimation/simulator_pool.h names it
// there) use it alike.
#ifndef STICKSLIP_SIMULATOR_POOL_H_
#define STICKSLIP_SIMULATOR_POOL_H_

#include <functional>
#include <memory>
#include <vector>

#include "stickslip/hybrid_simulator.h"

namespace stickslip {

class SimulatorPool {
 public:
  // `threads` simulators (and OpenMP threads in ForEach); 0 = one per
  // processor (omp_get_num_procs()). Negative values are taken as 0.
  explicit SimulatorPool(int threads = 0);
  // A pool of one simulator owned by the caller: ForEach runs its tasks one
  // after the other in the calling thread, with `borrowed`. For code that
  // already runs inside a parallel loop over simulators (one task per
  // simulator) and calls something that takes a pool.
  explicit SimulatorPool(HybridSimulator* borrowed);
  ~SimulatorPool();
  SimulatorPool(const SimulatorPool&) = delete;
  SimulatorPool& operator=(const SimulatorPool&) = delete;

  int size() const { return static_cast<int>(simulators_.size()); }
  HybridSimulator& simulator(int i) { return *simulators_[static_cast<size_t>(i)]; }

  // Calls task(i, simulator) for every i in [0, n): on size() OpenMP threads
  // (schedule dynamic, one index at a time) when size() > 1, else in order in
  // the calling thread. Each call gets the simulator of the thread that runs
  // it; no two concurrent calls share one. If tasks throw, the exception of
  // the lowest index is rethrown once every task has finished. Memory does
  // not grow with n.
  void ForEach(long n, const std::function<void(long i, HybridSimulator& simulator)>& task);

 private:
  std::vector<std::unique_ptr<HybridSimulator>> owned_;
  std::vector<HybridSimulator*> simulators_;
};

}  // namespace stickslip

#endif  // STICKSLIP_SIMULATOR_POOL_H_
