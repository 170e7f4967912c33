#pragma once
// Deterministic random numbers: the same seed gives the same stream on every platform and standard
// library (std::uniform_*_distribution and std::shuffle are implementation-defined, so we avoid them).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace n3dmm {

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}

  // splitmix64: tiny, fast, passes BigCrush, fully specified.
  uint64_t nextU64() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }

  // Uniform integer in [0, bound), bound > 0 (Lemire's rejection keeps it unbiased).
  uint64_t below(uint64_t bound) {
    uint64_t threshold = (0 - bound) % bound;
    for (;;) {
      uint64_t r = nextU64();
      if (r >= threshold) return r % bound;
    }
  }

  // Standard normal by Box-Muller (no cached second value, so streams stay simple to reason about).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

  template <typename T>
  void shuffle(std::vector<T>& items) {
    for (size_t i = items.size(); i > 1; --i) {
      size_t j = static_cast<size_t>(below(i));
      std::swap(items[i - 1], items[j]);
    }
  }

 private:
  uint64_t state_;
};

}  // namespace n3dmm
