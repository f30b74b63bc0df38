// Seeded, portable randomness. Every random choice in the project takes one of these.
//
//   core::Rng rng(seed);
//   float x = rng.uniform(0.f, 6.f);
//   int k = rng.integer(0, 3);   // inclusive bounds
//   core::Rng child = rng.fork(17);  // an independent stream, stable if the parent's use changes
//
// The standard library's distributions are implementation-defined, so their output can change
// between compilers; this class is fully specified (xoshiro256** seeded by splitmix64), so the same
// seed gives the same bytes.
#pragma once

#include <cmath>
#include <cstdint>

namespace skytopia::core {

class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (auto& s : s_) s = splitmix64(&x);
  }

  /// A new generator whose stream depends only on this one's seed state and `salt`.
  Rng fork(uint64_t salt) const { return Rng(s_[0] ^ (salt * 0x9E3779B97F4A7C15ull) ^ s_[3]); }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  float uniform(float lo, float hi) { return lo + static_cast<float>(uniform()) * (hi - lo); }
  /// Uniform integer in [lo, hi], both inclusive.
  int integer(int lo, int hi) {
    const uint64_t span = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
    return lo + static_cast<int>(next() % span);
  }
  bool chance(double p) { return uniform() < p; }
  /// Standard normal by Box–Muller.
  float normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t splitmix64(uint64_t* x) {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t s_[4];
};

}  // namespace skytopia::core
