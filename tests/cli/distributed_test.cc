// The stage loop of cli/executor.h on a single process (no MPI launcher):
// the same queue, batches and delivery that rank 0 runs under mpirun, here
// with its own compute threads only. Under mpirun the tests in mpi_test.cc
// add the messages. Also: the lossless payloads of distributed_search.h.
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

#include "executor.h"
#include "distributed_search.h"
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

TEST(Distributed, ASpentBudgetStopsHandingOutItems) {
  Processes processes;
  RunBudget budget;
  WorkItems w = Squares(5000, 2);
  w.budget = &budget;
  w.compute = [&budget](long i, HybridSimulator&) {
    if (i == 10) budget.stop = true;  // as a limit reached during item 10
    return Square(i);
  };
  for (long i = 0; i < 5000; ++i) w.todo.push_back(i);
  long delivered = 0;
  w.on_result = [&](long, const Json&) { return ++delivered > 0; };
  EXPECT_FALSE(RunWorkItems(processes, w));
  // Items 0 .. 10 were handed out before the stop and come back; so do the
  // items queued after them (at most four per thread ahead), but far from
  // all 5000.
  EXPECT_GE(delivered, 11);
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

// The payloads of the multi-start and global-point stages carry every
// double exactly, through the text rank 0 receives (dump, then the strict
// parser): shortest round-trip decimals for finite values (0.1, -0 and a
// subnormal included), strings for NaN and the infinities (JSON has no
// numbers for them).
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(DistributedSearch, PayloadsCarryEveryDoubleExactly) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> values = {0.1, -0.0, 4.9406564584124654e-324, 1.0 / 3.0,
                                      -1.7976931348623157e308, inf, -inf};
  identify::StartOutcome o;
  o.report.index = 3;
  o.report.ok = true;
  o.report.message = "Function tolerance reached.";
  o.report.initial = values;
  o.report.estimate = {std::exp(1.0), nan};
  o.report.cost = inf;
  o.report.simulations = 123456789012L;
  o.report.stages.resize(2);
  o.report.stages[1].horizon = 0.2;
  o.report.stages[1].cost = 2.0 / 3.0;
  o.z = {std::log(0.3), -inf};
  const identify::StartOutcome back =
      StartOutcomeFromJson(ParseJsonText(StartOutcomeToJson(o).dump(), "payload"));
  EXPECT_EQ(back.report.index, 3);
  EXPECT_EQ(back.report.message, o.report.message);
  EXPECT_EQ(back.report.simulations, o.report.simulations);
  ASSERT_EQ(back.report.initial.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    EXPECT_TRUE(SameBits(back.report.initial[i], values[i])) << i;
  }
  EXPECT_TRUE(SameBits(back.report.estimate[0], std::exp(1.0)));
  EXPECT_TRUE(std::isnan(back.report.estimate[1]));
  EXPECT_EQ(back.report.cost, inf);
  ASSERT_EQ(back.report.stages.size(), 2u);
  EXPECT_TRUE(SameBits(back.report.stages[1].cost, 2.0 / 3.0));
  EXPECT_TRUE(SameBits(back.z[0], std::log(0.3)));
  EXPECT_EQ(back.z[1], -inf);

  optimize::PointEvaluation e;
  e.x = {0.1, 0.7};
  e.params = values;
  e.score.ok = true;
  e.score.objective = 1.0 / 7.0;
  e.score.relative_std_errors = {nan, 0.3};
  e.score.constraints.power = nan;  // not measured
  e.score.constraints.violation = -0.25;
  e.feasible = true;
  e.value = 1.0 / 7.0;
  e.simulations = 3;
  const optimize::PointEvaluation eb =
      PointEvaluationFromJson(ParseJsonText(PointEvaluationToJson(e).dump(), "payload"));
  EXPECT_EQ(eb.x, e.x);
  for (size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(SameBits(eb.params[i], values[i])) << i;
  EXPECT_TRUE(SameBits(eb.score.objective, 1.0 / 7.0));
  EXPECT_TRUE(std::isnan(eb.score.relative_std_errors[0]));
  EXPECT_TRUE(std::isnan(eb.score.constraints.power));
  EXPECT_EQ(eb.score.constraints.violation, -0.25);
  EXPECT_TRUE(eb.feasible);
  EXPECT_EQ(eb.simulations, 3);
}

}  // namespace
}  // namespace stickslip::cli::testing
