#include "thread_check.h"

#include <pthread.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "errors.h"

namespace stickslip::cli {
namespace {

struct Gate {
  std::mutex mutex;
  std::condition_variable opened;
  bool open{false};
};

void* WaitAtGate(void* arg) {
  Gate* gate = static_cast<Gate*>(arg);
  std::unique_lock<std::mutex> lock(gate->mutex);
  gate->opened.wait(lock, [gate] { return gate->open; });
  return nullptr;
}

}  // namespace

int StartableThreads(int wanted) {
  Gate gate;
  std::vector<pthread_t> started;
  started.reserve(static_cast<size_t>(std::max(wanted, 0)));
  // Every thread stays alive until the last one is started, so that the
  // stacks they reserve add up as a team's would.
  for (int i = 0; i < wanted; ++i) {
    pthread_t t;
    if (pthread_create(&t, nullptr, &WaitAtGate, &gate) != 0) break;
    started.push_back(t);
  }
  {
    std::lock_guard<std::mutex> lock(gate.mutex);
    gate.open = true;
  }
  gate.opened.notify_all();
  for (pthread_t t : started) pthread_join(t, nullptr);
  return static_cast<int>(started.size());
}

void CheckThreadsCanStart(int threads, const char* what) {
  const int workers =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int wanted = workers + 1;
  const int started = StartableThreads(wanted);
  if (started < wanted) {
    throw InputError(std::string(what) + " = " + std::to_string(threads) +
                     ": this process can start only " + std::to_string(started) +
                     " more threads (its address-space or process limit: ulimit -v, -u); "
                     "ask for fewer threads");
  }
}

}  // namespace stickslip::cli
