#include "stickslip/estimation/start_design.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace stickslip::estimation {

namespace {

// Uniform in [0, 1) from the top 53 bits.
double Uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

std::vector<std::vector<double>> EmptyPoints(int n, int d) {
  return std::vector<std::vector<double>>(static_cast<size_t>(std::max(n, 0)),
                                          std::vector<double>(static_cast<size_t>(std::max(d, 0))));
}

}  // namespace

const char* StartDesignName(StartDesign design) {
  return design == StartDesign::kHalton ? "halton" : "lhs";
}

unsigned NthPrime(int k) {
  int count = 0;
  for (unsigned p = 2;; ++p) {
    bool prime = true;
    for (unsigned q = 2; q * q <= p; ++q) {
      if (p % q == 0) {
        prime = false;
        break;
      }
    }
    if (prime && count++ == k) return p;
  }
}

double RadicalInverse(unsigned long index, unsigned base) {
  double result = 0.0, f = 1.0 / base;
  while (index > 0) {
    result += f * static_cast<double>(index % base);
    index /= base;
    f /= base;
  }
  return result;
}

std::vector<std::vector<double>> HaltonPoints(int n, int d, std::uint64_t seed) {
  std::vector<std::vector<double>> points = EmptyPoints(n, d);
  std::mt19937_64 engine(seed);
  std::vector<double> shift(points.empty() ? 0 : points[0].size());
  std::vector<unsigned> bases(shift.size());
  for (size_t k = 0; k < shift.size(); ++k) {
    shift[k] = Uniform01(engine);
    bases[k] = NthPrime(static_cast<int>(k));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t k = 0; k < shift.size(); ++k) {
      const double u = RadicalInverse(i + 1, bases[k]) + shift[k];
      points[i][k] = u - std::floor(u);
    }
  }
  return points;
}

std::vector<std::vector<double>> LatinHypercubePoints(int n, int d, std::uint64_t seed) {
  std::vector<std::vector<double>> points = EmptyPoints(n, d);
  std::mt19937_64 engine(seed);
  for (int k = 0; k < d && n > 0; ++k) {
    std::vector<int> strata(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) strata[static_cast<size_t>(i)] = i;
    for (int i = n - 1; i > 0; --i) {
      const int j = static_cast<int>(engine() % static_cast<std::uint64_t>(i + 1));
      std::swap(strata[static_cast<size_t>(i)], strata[static_cast<size_t>(j)]);
    }
    for (int i = 0; i < n; ++i) {
      points[static_cast<size_t>(i)][static_cast<size_t>(k)] =
          (strata[static_cast<size_t>(i)] + Uniform01(engine)) / n;
    }
  }
  return points;
}

std::vector<std::vector<double>> StartDesignPoints(StartDesign design, int n, int d,
                                                   std::uint64_t seed) {
  return design == StartDesign::kHalton ? HaltonPoints(n, d, seed)
                                        : LatinHypercubePoints(n, d, seed);
}

}  // namespace stickslip::estimation
