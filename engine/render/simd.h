// Small float and int vectors (GCC/Clang vector extensions) for the tile rasterizer's pixel rows.
//
//   using L = simd::Lanes<4>;
//   L::F x = simd::iota<L::F>(0.f);          // 0, 1, 2, 3
//   L::I m = x < 2.f;                        // -1 where true, 0 where false
//   x = m ? simd::exp_nonpositive<L>(-x) : x;
//
// Four lanes is the width every x86-64 (SSE2) and ARM (NEON) target has in hardware; eight lanes
// is one AVX2 register and is only used inside functions compiled for AVX2. (Generic vectors wider
// than the target get their comparisons split into scalar code, which is slower than none.)
#pragma once

#include <cstdint>
#include <cstring>

// Passing 32-byte vectors to the always-inlined helpers never crosses an ABI boundary.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace skytopia::render::simd {

template <int N>
struct Lanes {
  static constexpr int kCount = N;
  typedef float F __attribute__((vector_size(N * sizeof(float))));
  typedef int32_t I __attribute__((vector_size(N * sizeof(int32_t))));
};

template <typename F>
[[gnu::always_inline]] inline F iota(float start) {
  F v;
  for (int i = 0; i < static_cast<int>(sizeof(F) / sizeof(float)); ++i) {
    v[i] = start + static_cast<float>(i);
  }
  return v;
}

template <typename F>
[[gnu::always_inline]] inline F splat(float f) {
  return F{} + f;
}

template <typename F>
[[gnu::always_inline]] inline F min(F a, F b) {
  return a < b ? a : b;
}

template <typename F>
[[gnu::always_inline]] inline F max(F a, F b) {
  return a > b ? a : b;
}

/// True when any lane of a comparison mask is set.
template <typename I>
[[gnu::always_inline]] inline bool any(I m) {
  uint64_t words[sizeof(I) / sizeof(uint64_t)];
  std::memcpy(words, &m, sizeof words);
  uint64_t acc = 0;
  for (uint64_t w : words) acc |= w;
  return acc != 0;
}

/// e^x for x ≤ 0, within 2e-7 relative of std::exp above −87 and 0 below: 2^(x·log2 e) split
/// into an integer power (built in the exponent bits) and a degree-6 Taylor polynomial of 2^f on
/// f ∈ [−0.5, 0.5].
template <typename L>
[[gnu::always_inline]] inline typename L::F exp_nonpositive(typename L::F x) {
  using F = typename L::F;
  using I = typename L::I;
  constexpr float kLog2e = 1.44269504088896341f;
  const F t = max(x * kLog2e, splat<F>(-126.f));
  const I n = __builtin_convertvector(t - 0.5f, I);  // round to nearest for t ≤ 0
  const F f = t - __builtin_convertvector(n, F);
  F p = splat<F>(1.540353e-4f);
  p = p * f + 1.333356e-3f;
  p = p * f + 9.618129e-3f;
  p = p * f + 5.550411e-2f;
  p = p * f + 2.402265e-1f;
  p = p * f + 6.931472e-1f;
  p = p * f + 1.f;
  I bits;
  std::memcpy(&bits, &p, sizeof bits);
  bits += n << 23;
  F out;
  std::memcpy(&out, &bits, sizeof out);
  return x < -87.f ? F{} : out;
}

}  // namespace skytopia::render::simd
