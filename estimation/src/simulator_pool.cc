#include "stickslip/estimation/simulator_pool.h"

#include <omp.h>

#include <algorithm>
#include <exception>

namespace stickslip::estimation {

SimulatorPool::SimulatorPool(int threads) {
  const int n = threads > 0 ? threads : std::max(omp_get_num_procs(), 1);
  for (int i = 0; i < n; ++i) {
    owned_.push_back(std::make_unique<HybridSimulator>());
    simulators_.push_back(owned_.back().get());
  }
}

SimulatorPool::SimulatorPool(HybridSimulator* borrowed) : simulators_{borrowed} {}

SimulatorPool::~SimulatorPool() = default;

void SimulatorPool::ForEach(long n,
                            const std::function<void(long, HybridSimulator&)>& task) {
  if (n <= 0) return;
  std::vector<std::exception_ptr> failures(static_cast<size_t>(n));
  auto run = [&](long i, HybridSimulator& sim) {
    try {
      task(i, sim);
    } catch (...) {
      failures[static_cast<size_t>(i)] = std::current_exception();
    }
  };
  if (size() == 1) {
    for (long i = 0; i < n; ++i) run(i, *simulators_[0]);
  } else {
#pragma omp parallel for schedule(dynamic, 1) num_threads(size())
    for (long i = 0; i < n; ++i) {
      run(i, *simulators_[static_cast<size_t>(omp_get_thread_num())]);
    }
  }
  for (const std::exception_ptr& f : failures) {
    if (f) std::rethrow_exception(f);
  }
}

}  // namespace stickslip::estimation
