#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace flotilla {

// Small, fast, reproducible generator (xoshiro128+ seeded by splitmix64). Each environment
// or actor owns one, seeded from (seed, stream), so results never depend on thread count.
class Rng {
 public:
  Rng(uint64_t seed, uint64_t stream) { Seed(seed, stream); }

  void Seed(uint64_t seed, uint64_t stream) {
    uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * (stream + 1));
    for (uint32_t& word : s_) word = static_cast<uint32_t>(SplitMix(x) >> 32);
  }

  uint32_t NextU32() {
    const uint32_t result = s_[0] + s_[3];
    const uint32_t t = s_[1] << 9;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 11) | (s_[3] >> 21);
    return result;
  }

  // The whole generator state, for checkpoints: SetState(State()) continues the stream.
  using State = std::array<uint32_t, 4>;
  State state() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  void SetState(const State& s) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

  // Uniform in [0, 1), 24 bits of mantissa.
  float Uniform() { return static_cast<float>(NextU32() >> 8) * (1.0f / 16777216.0f); }
  float Uniform(float lo, float hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n).
  uint32_t Below(uint32_t n) {
    return static_cast<uint32_t>((static_cast<uint64_t>(NextU32()) * n) >> 32);
  }
  // Standard normal (Box-Muller; one value per call keeps the stream simple to reason about).
  float Normal() {
    const float u1 = 1.0f - Uniform();  // (0, 1]
    const float u2 = Uniform();
    return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853071795864f * u2);
  }

 private:
  static uint64_t SplitMix(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  uint32_t s_[4] = {};
};

}  // namespace flotilla
