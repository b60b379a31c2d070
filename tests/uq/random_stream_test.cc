// Counter-based streams: Philox4x64-10 against Random123's known-answer
// vectors, random access equal to sequential reading, and the uniform map's
// open interval.
#include <set>

#include <gtest/gtest.h>

#include "stickslip/uq/distribution.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {
namespace {

TEST(Philox, MatchesRandom123KnownAnswers) {
  // Random123's kat_vectors ("philox4x64 10 ..."): the all-zero and the pi
  // digits counter/key pairs.
  EXPECT_EQ(Philox4x64({0, 0, 0, 0}, {0, 0}),
            (std::array<std::uint64_t, 4>{0x16554d9eca36314cull, 0xdb20fe9d672d0fdcull,
                                          0xd7e772cee186176bull, 0x7e68b68aec7ba23bull}));
  EXPECT_EQ(Philox4x64({0x243f6a8885a308d3ull, 0x13198a2e03707344ull, 0xa4093822299f31d0ull,
                        0x082efa98ec4e6c89ull},
                       {0x452821e638d01377ull, 0xbe5466cf34e90c6cull}),
            (std::array<std::uint64_t, 4>{0xa528f45403e61d95ull, 0x38c72dbd566e9788ull,
                                          0xa5a1610e72fd18b5ull, 0x57bd43b5e52b7fe6ull}));
}

TEST(CounterStream, RandomAccessEqualsSequentialReading) {
  CounterStream a(7, 12345, 1);
  const CounterStream b(7, 12345, 1);
  for (std::uint64_t n = 0; n < 41; ++n) {
    EXPECT_EQ(a.NextBits(), b.BitsAt(n)) << n;
    EXPECT_EQ(a.position(), n + 1);
  }
  // The contract's layout: value n is word n mod 4 of Philox({n / 4, stream, 0, 0}, {seed, key}).
  EXPECT_EQ(b.BitsAt(9), Philox4x64({2, 1, 0, 0}, {7, 12345})[1]);
}

TEST(CounterStream, SeedKeyAndStreamEachGiveOtherNumbers) {
  std::set<std::uint64_t> firsts;
  for (std::uint64_t seed : {1ull, 2ull})
    for (std::uint64_t key : {0ull, 1ull, 1000000ull})
      for (std::uint64_t stream : {1ull, 2ull}) firsts.insert(CounterStream(seed, key, stream).BitsAt(0));
  EXPECT_EQ(firsts.size(), 12u);  // 64-bit collisions among 12 values: probability ~ 4e-18
}

TEST(BitsToUniform, IsInsideTheOpenUnitIntervalAtBothEnds) {
  EXPECT_EQ(BitsToUniform(0), kSmallestU);
  EXPECT_EQ(BitsToUniform(~std::uint64_t{0}), kLargestU);
  EXPECT_LT(kLargestU, 1.0);
  EXPECT_GT(kSmallestU, 0.0);
  // The top 52 bits decide: 2^63 is the middle, exactly (2^51 + 1/2) 2^-52.
  EXPECT_EQ(BitsToUniform(std::uint64_t{1} << 63), 0.5 + 0x1.0p-53);
  // Every value is exact: k + 1/2 < 2^52 fits in a double's 53 bits.
  EXPECT_EQ(1.0 - BitsToUniform(~std::uint64_t{0}), 0x1.0p-53);
}

}  // namespace
}  // namespace stickslip::uq
