// tests/uq/run_all.h — every sample of an ensemble problem on `threads`
// threads, keyed by index (shared by the ensemble tests).
#ifndef STICKSLIP_TESTS_UQ_RUN_ALL_H_
#define STICKSLIP_TESTS_UQ_RUN_ALL_H_

#include <map>

#include "stickslip/uq/ensemble.h"

namespace stickslip::uq::testing {

inline std::map<long, SampleRecord> RunAll(const EnsembleProblem& p, int threads) {
  SimulatorPool pool(threads);
  std::map<long, SampleRecord> out;
  RunSamples(p, 0, p.design.samples, {}, pool,
             [&](const SampleRecord& r) { out.emplace(r.index, r); });
  return out;
}

}  // namespace stickslip::uq::testing

#endif  // STICKSLIP_TESTS_UQ_RUN_ALL_H_
