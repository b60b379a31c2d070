// identify/src/start_design.h — seeded space-filling points in [0, 1)^d for
// multi-start fits.
//
//   Halton: the radical-inverse sequence in the first d prime bases, skipping
//           index 0, with a Cranley–Patterson rotation (u + shift mod 1, one
//           shift per dimension drawn from mt19937_64(seed)): low-discrepancy
//           and still different for each seed.
//   Latin hypercube: each dimension cut into n strata, one point per stratum,
//           strata permuted and jittered with mt19937_64(seed).
#ifndef STICKSLIP_IDENTIFY_SRC_START_DESIGN_H_
#define STICKSLIP_IDENTIFY_SRC_START_DESIGN_H_

#include <cstdint>
#include <vector>

#include "stickslip/identify/fit.h"

namespace stickslip::identify::internal {

// n points of dimension d, each coordinate in [0, 1).
std::vector<std::vector<double>> StartDesignPoints(StartDesign design, int n, int d,
                                                   std::uint64_t seed);

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_START_DESIGN_H_
