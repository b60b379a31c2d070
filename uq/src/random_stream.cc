#include "stickslip/uq/random_stream.h"

#include <Random123/philox.h>

namespace stickslip::uq {

std::array<std::uint64_t, 4> Philox4x64(const std::array<std::uint64_t, 4>& counter,
                                        const std::array<std::uint64_t, 2>& key) {
  r123::Philox4x64 philox;
  const r123::Philox4x64::ctr_type c = {{counter[0], counter[1], counter[2], counter[3]}};
  const r123::Philox4x64::key_type k = {{key[0], key[1]}};
  const r123::Philox4x64::ctr_type r = philox(c, k);
  return {r.v[0], r.v[1], r.v[2], r.v[3]};
}

double BitsToUniform(std::uint64_t bits) {
  return (static_cast<double>(bits >> 12) + 0.5) * 0x1.0p-52;
}

std::uint64_t CounterStream::BitsAt(std::uint64_t n) const {
  return Philox4x64({n / 4, stream_, 0, 0}, {seed_, key_})[n % 4];
}

std::uint64_t CounterStream::NextBits() {
  const std::uint64_t n = position_++;
  if (n / 4 != block_index_) {
    block_index_ = n / 4;
    block_ = Philox4x64({block_index_, stream_, 0, 0}, {seed_, key_});
  }
  return block_[n % 4];
}

}  // namespace stickslip::uq
