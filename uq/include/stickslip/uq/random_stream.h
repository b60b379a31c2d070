// stickslip/uq/random_stream.h — counter-based random numbers: the n-th
// uniform of a stream is a pure function of (seed, key, stream, n).
//
// Random123's Philox4x64-10 (Salmon et al., "Parallel random numbers: as easy
// as 1, 2, 3", SC 2011; Debian librandom123-dev) encrypts a 256-bit counter
// under a 128-bit key. Here the key is (seed, key) — the ensemble's seed and
// the sample index — and the counter is (n / 4, stream, 0, 0); word n mod 4
// of the output is the n-th 64-bit value. Sample k therefore gets the same
// numbers whichever thread computes it, in whatever order, on however many
// processes; there is no generator state to hand over or skip ahead.
// Distinct streams of one sample (its scalar inputs, its friction field, ...)
// never share a counter, so drawing more from one does not shift another.
//
// Uniforms are (top 52 bits + 1/2) 2^-52 (Random123's
// u01fixedpt_open_open_64_double), in [kSmallestU, kLargestU]
// (distribution.h): never 0 or 1, so every quantile is finite.
#ifndef STICKSLIP_UQ_RANDOM_STREAM_H_
#define STICKSLIP_UQ_RANDOM_STREAM_H_

#include <array>
#include <cstdint>

namespace stickslip::uq {

// Philox4x64-10 of `counter` under `key`: the raw block (for tests against
// Random123's known-answer vectors and for the streams below).
std::array<std::uint64_t, 4> Philox4x64(const std::array<std::uint64_t, 4>& counter,
                                        const std::array<std::uint64_t, 2>& key);

// ((bits >> 12) + 1/2) 2^-52: a 64-bit value as a uniform in (0, 1), exact.
double BitsToUniform(std::uint64_t bits);

// Reading a stream front to back; cheap to make (no state but the position).
class CounterStream {
 public:
  CounterStream(std::uint64_t seed, std::uint64_t key, std::uint64_t stream)
      : seed_(seed), key_(key), stream_(stream) {}

  // The n-th 64-bit value of the stream, for any n (random access).
  std::uint64_t BitsAt(std::uint64_t n) const;
  // The next value / uniform in (0, 1); position() counts the values read.
  std::uint64_t NextBits();
  double NextUniform() { return BitsToUniform(NextBits()); }
  std::uint64_t position() const { return position_; }

 private:
  std::uint64_t seed_, key_, stream_;
  std::uint64_t position_{0};
  // The last block computed and its counter (n / 4), to use all 4 words.
  std::array<std::uint64_t, 4> block_{};
  std::uint64_t block_index_{~std::uint64_t{0}};
};

}  // namespace stickslip::uq

#endif  // STICKSLIP_UQ_RANDOM_STREAM_H_
