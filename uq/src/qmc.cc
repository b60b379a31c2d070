#include "stickslip/uq/qmc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/random/sobol.hpp>

#include "stickslip/estimation/start_design.h"
#include "stickslip/uq/distribution.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {

namespace {

constexpr int kMaxHaltonDimension = 1000;

double ClampToStreamRange(double u) { return std::fmin(std::fmax(u, kSmallestU), kLargestU); }

}  // namespace

const char* QmcSequenceName(QmcSequence s) {
  return s == QmcSequence::kSobol ? "sobol" : "halton";
}

bool ParseQmcSequence(const std::string& name, QmcSequence* s) {
  if (name == "sobol") {
    *s = QmcSequence::kSobol;
  } else if (name == "halton") {
    *s = QmcSequence::kHalton;
  } else {
    return false;
  }
  return true;
}

int MaxQmcDimension(QmcSequence s) {
  return s == QmcSequence::kSobol
             ? static_cast<int>(BOOST_RANDOM_SOBOL_MAX_DIMENSION)
             : kMaxHaltonDimension;
}

RandomizedQmc::RandomizedQmc(QmcSequence sequence, int dimension, std::uint64_t seed,
                             std::uint64_t replicate)
    : sequence_(sequence), dimension_(dimension) {
  if (dimension < 0 || dimension > MaxQmcDimension(sequence)) {
    throw std::invalid_argument("RandomizedQmc: dimension " + std::to_string(dimension) +
                                " outside [0, " +
                                std::to_string(MaxQmcDimension(sequence)) + "]");
  }
  CounterStream stream(seed, replicate, kQmcShiftStream);
  for (int k = 0; k < dimension; ++k) {
    shift_.push_back(stream.NextBits());
    if (sequence == QmcSequence::kHalton) bases_.push_back(estimation::NthPrime(k));
  }
}

std::vector<double> RandomizedQmc::Point(std::uint64_t index) const {
  std::vector<double> u(static_cast<size_t>(dimension_));
  if (dimension_ == 0) return u;
  if (sequence_ == QmcSequence::kSobol) {
    // Boost's engine starts at the standard sequence's point 1 (it skips the
    // origin); seed(i - 1) puts it at point i.
    std::vector<std::uint64_t> bits(u.size(), 0);
    if (index > 0) {
      boost::random::sobol engine(u.size());
      engine.seed(index - 1);
      for (std::uint64_t& b : bits) b = engine();
    }
    for (size_t k = 0; k < u.size(); ++k) u[k] = BitsToUniform(bits[k] ^ shift_[k]);
  } else {
    for (size_t k = 0; k < u.size(); ++k) {
      const double x = estimation::RadicalInverse(index, bases_[k]) +
                       BitsToUniform(shift_[k]);
      u[k] = ClampToStreamRange(x - std::floor(x));
    }
  }
  return u;
}

}  // namespace stickslip::uq
