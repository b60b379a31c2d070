#include "stickslip/simulator_pool.h"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <mutex>

namespace stickslip {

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
  // The exception of the lowest failing index, kept in one slot.
  std::mutex failure_mutex;
  std::exception_ptr failure;
  long failure_index = n;
  auto run = [&](long i, HybridSimulator& sim) {
    try {
      task(i, sim);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (i < failure_index) {
        failure_index = i;
        failure = std::current_exception();
      }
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
  if (failure) std::rethrow_exception(failure);
}

}  // namespace stickslip
