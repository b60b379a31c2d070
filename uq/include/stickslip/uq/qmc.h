// stickslip/uq/qmc.h — randomised quasi-Monte Carlo points with random
// access: point i of replicate r is a pure function of (seed, r, i).
//
//   sobol:  Sobol' points (Boost.Random's boost::random::sobol, Joe and
//           Kuo's direction numbers, up to 3667 dimensions) in Gray-code
//           order, point 0 = the origin, so that the first 2^m points form a
//           (t, m, s)-net; randomised per replicate by a random digital shift
//           (each coordinate's 64 bits XORed with 64 random bits), which keeps
//           the net property and makes every point uniform on (0, 1)^s.
//   halton: Halton points (radical inverse of i in the k-th prime base,
//           estimation::RadicalInverse), point 0 = the origin, randomised per
//           replicate by a Cranley–Patterson rotation u + s_k mod 1.
//
// Either way the average over a replicate's points is an unbiased estimate
// of the integral, and independent replicates give its error bar (the
// spread of the replicate means). The shifts are drawn from the counter
// stream (random_stream.h) keyed by (seed, replicate) on a stream id of
// their own.
#ifndef STICKSLIP_UQ_QMC_H_
#define STICKSLIP_UQ_QMC_H_

#include <cstdint>
#include <string>
#include <vector>

namespace stickslip::uq {

enum class QmcSequence { kSobol, kHalton };
const char* QmcSequenceName(QmcSequence s);  // "sobol", "halton"
bool ParseQmcSequence(const std::string& name, QmcSequence* s);

// Largest dimension each sequence supports (Sobol: Boost's table; Halton:
// bases up to the 1000th prime, beyond which its projections degrade).
int MaxQmcDimension(QmcSequence s);

// Stream id of the replicate shifts in CounterStream(seed, replicate, id).
constexpr std::uint64_t kQmcShiftStream = 0x716d632d73686966ull;  // "qmc-shif"

class RandomizedQmc {
 public:
  // `dimension` in [0, MaxQmcDimension(sequence)]; throws std::invalid_argument
  // otherwise.
  RandomizedQmc(QmcSequence sequence, int dimension, std::uint64_t seed,
                std::uint64_t replicate);

  int dimension() const { return dimension_; }
  // Point `index` (0, 1, ...; index < 2^63) of this replicate: `dimension()`
  // coordinates, each in [kSmallestU, kLargestU] (distribution.h).
  std::vector<double> Point(std::uint64_t index) const;

 private:
  QmcSequence sequence_;
  int dimension_;
  std::vector<std::uint64_t> shift_;  // per coordinate: XOR bits or the rotation's bits
  std::vector<unsigned> bases_;       // halton: the prime base per coordinate
};

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_QMC_H_
