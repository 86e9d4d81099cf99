#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace flotilla {

// A fast 64-bit content checksum: eight lanes of Fletcher-style sums over 32-bit words
// (sum and sum of sums, modulo 2^32, so values and their order count), mixed with the
// length at the end. The lanes are independent, so the compiler vectorises the loop. Not
// cryptographic: it catches truncation and corruption in transit, at memory speed.
// AddFloats() also reports whether every float it saw was finite, in the same pass.
class Checksum {
 public:
  void Add(const void* data, size_t n) { Scan(data, n, nullptr); }
  // Adds n floats; clears *all_finite if any is NaN or infinite.
  void AddFloats(const float* data, size_t n, bool* all_finite) {
    Scan(data, n * sizeof(float), all_finite);
  }
  uint64_t value() const {
    uint64_t h = length_ * kMix1;
    for (int i = 0; i < kLanes; ++i) {
      h = (h ^ sum_[i]) * kMix2;
      h = (h ^ sum2_[i]) * kMix1;
      h ^= h >> 29;
    }
    h ^= h >> 32;
    h *= kMix2;
    return h ^ (h >> 31);
  }

 private:
  static constexpr int kLanes = 8;
  static constexpr uint64_t kMix1 = 0x9E3779B185EBCA87ULL;
  static constexpr uint64_t kMix2 = 0xC2B2AE3D27D4EB4FULL;
  static constexpr uint32_t kExp = 0x7F800000u;  // all exponent bits set: NaN or infinity

  void Scan(const void* data, size_t n, bool* all_finite) {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t i = 0;
    uint32_t bad[kLanes] = {};
#if defined(__SSE2__)
    // Two 4-lane halves in SSE2 registers (every x86-64 has SSE2); the scalar loop below is
    // the same arithmetic for other machines.
    __m128i s1a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sum_));
    __m128i s1b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sum_ + 4));
    __m128i s2a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sum2_));
    __m128i s2b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sum2_ + 4));
    const __m128i exp = _mm_set1_epi32(static_cast<int>(kExp));
    __m128i bad_v = _mm_setzero_si128();
    for (; i + 32 <= n; i += 32) {
      const __m128i wa = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
      const __m128i wb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 16));
      s1a = _mm_add_epi32(s1a, wa);
      s1b = _mm_add_epi32(s1b, wb);
      s2a = _mm_add_epi32(s2a, s1a);
      s2b = _mm_add_epi32(s2b, s1b);
      bad_v = _mm_or_si128(bad_v, _mm_cmpeq_epi32(_mm_and_si128(wa, exp), exp));
      bad_v = _mm_or_si128(bad_v, _mm_cmpeq_epi32(_mm_and_si128(wb, exp), exp));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(sum_), s1a);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(sum_ + 4), s1b);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(sum2_), s2a);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(sum2_ + 4), s2b);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(bad), bad_v);
#else
    uint32_t w[kLanes];
    for (; i + sizeof(w) <= n; i += sizeof(w)) {
      std::memcpy(w, p + i, sizeof(w));
      for (int l = 0; l < kLanes; ++l) {
        sum_[l] += w[l];
        sum2_[l] += sum_[l];
        bad[l] |= static_cast<uint32_t>((w[l] & kExp) == kExp);
      }
    }
#endif
    uint32_t any_bad = 0;
    for (uint32_t b : bad) any_bad |= b;
    for (; i + 4 <= n; i += 4) {
      uint32_t x;
      std::memcpy(&x, p + i, 4);
      sum_[0] += x;
      sum2_[0] += sum_[0];
      any_bad |= static_cast<uint32_t>((x & kExp) == kExp);
    }
    for (; i < n; ++i) {
      sum_[1] += p[i];
      sum2_[1] += sum_[1];
    }
    length_ += n;
    if (all_finite != nullptr && any_bad != 0) *all_finite = false;
  }

  uint32_t sum_[kLanes] = {1, 2, 3, 4, 5, 6, 7, 8};
  uint32_t sum2_[kLanes] = {};
  uint64_t length_ = 0;
};

}  // namespace flotilla
