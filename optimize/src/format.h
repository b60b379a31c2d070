// Internal constants and helpers shared by the optimize sources.
#ifndef STICKSLIP_OPTIMIZE_SRC_FORMAT_H_
#define STICKSLIP_OPTIMIZE_SRC_FORMAT_H_

#include "stickslip/format.h"

namespace stickslip::optimize::internal {

constexpr double kTwoPi = 6.283185307179586;

}  // namespace stickslip::optimize::internal

#endif  // STICKSLIP_OPTIMIZE_SRC_FORMAT_H_
