// Internal: the arrays the flow, the automaton, the integrators and the
// hybrid loop share: the continuous state y[kStateSize] = (alpha [rad],
// omega [rad/s], c [A]) and the witness values g[kMaxWitnesses] of the
// current location (automaton.h; slots a location does not use read 1).
#ifndef STICKSLIP_SRC_STATE_H_
#define STICKSLIP_SRC_STATE_H_

namespace stickslip {
namespace internal {

enum : int { kAlpha = 0, kOmega = 1, kCurrent = 2, kStateSize = 3 };

// Witness slots per location: the largest count in the automaton's table
// (a static_assert in automaton.cc keeps them in step).
constexpr int kMaxWitnesses = 4;

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_STATE_H_
