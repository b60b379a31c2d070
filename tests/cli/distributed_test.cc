// The stage loop of cli/distributed.h on a single process (no MPI launcher):
// the same queue, batches and delivery that rank 0 runs under mpirun, here
// with its own compute threads only. Under mpirun the tests in mpi_test.cc
// add the messages.
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

#include "distributed.h"
#include "errors.h"

namespace stickslip::cli::testing {
namespace {

// A work item whose payload is a known function of its index.
Json Square(long i) { return Json{{"i", i}, {"square", i * i}}; }

WorkItems Squares(long n, int threads) {
  WorkItems w;
  w.noun = "squares";
  w.items = n;
  w.threads = threads;
  w.compute = [](long i, HybridSimulator&) { return Square(i); };
  return w;
}

TEST(Distributed, EveryItemOfTodoComesBackOnceWithItsPayload) {
  Processes processes(nullptr, nullptr);
  ASSERT_FALSE(processes.distributed());
  WorkItems w = Squares(500, 2);
  for (long i = 0; i < 500; i += 3) w.todo.push_back(i);  // as if the rest were journaled
  std::map<long, int> seen;
  w.on_result = [&](long i, const Json& payload) {
    ++seen[i];
    EXPECT_EQ(payload, Square(i));
    return true;
  };
  EXPECT_TRUE(RunWorkItems(processes, w));
  ASSERT_EQ(seen.size(), w.todo.size());
  for (long i : w.todo) EXPECT_EQ(seen[i], 1) << i;
}

TEST(Distributed, OnResultFalseStopsHandingOutItems) {
  Processes processes(nullptr, nullptr);
  WorkItems w = Squares(5000, 2);
  for (long i = 0; i < 5000; ++i) w.todo.push_back(i);
  long delivered = 0;
  w.on_result = [&](long, const Json&) { return ++delivered < 5; };
  EXPECT_FALSE(RunWorkItems(processes, w));
  // Items already queued still come back (at most four per thread were
  // handed out ahead), but far from all 5000.
  EXPECT_GE(delivered, 5);
  EXPECT_LT(delivered, 100);
}

TEST(Distributed, AFailingItemFailsTheStageNamingIt) {
  Processes processes(nullptr, nullptr);
  WorkItems w = Squares(20, 1);
  w.compute = [](long i, HybridSimulator&) {
    if (i == 7) throw std::runtime_error("no square for seven");
    return Square(i);
  };
  for (long i = 0; i < 20; ++i) w.todo.push_back(i);
  w.on_result = [](long, const Json&) { return true; };
  try {
    RunWorkItems(processes, w);
    FAIL() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("squares item 7: no square for seven"), std::string::npos)
        << e.what();
  }
}

TEST(Distributed, EmptyTodoReturnsAtOnce) {
  Processes processes(nullptr, nullptr);
  WorkItems w = Squares(10, 2);
  w.on_result = [](long, const Json&) {
    ADD_FAILURE() << "nothing to deliver";
    return true;
  };
  EXPECT_TRUE(RunWorkItems(processes, w));
}

}  // namespace
}  // namespace stickslip::cli::testing
