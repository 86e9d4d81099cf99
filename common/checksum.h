#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace flotilla {

// A fast 64-bit content checksum (four multiply-rotate lanes over 8-byte words, then the
// tail byte by byte). Not cryptographic: it catches truncation and corruption in transit.
class Checksum {
 public:
  void Add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t i = 0;
    for (; i + 32 <= n; i += 32) {
      for (int lane = 0; lane < 4; ++lane) {
        uint64_t w;
        std::memcpy(&w, p + i + 8 * lane, 8);
        lanes_[lane] = Rotl(lanes_[lane] + w * kPrime2, 31) * kPrime1;
      }
    }
    for (; i < n; ++i) lanes_[0] = (lanes_[0] ^ p[i]) * kPrime3;
    length_ += n;
  }
  uint64_t value() const {
    uint64_t h = length_ * kPrime3;
    for (uint64_t l : lanes_) h = Rotl(h ^ (l * kPrime2), 27) * kPrime1 + kPrime3;
    h ^= h >> 33;
    h *= kPrime2;
    return h ^ (h >> 29);
  }

 private:
  static constexpr uint64_t kPrime1 = 0x9E3779B185EBCA87ULL;
  static constexpr uint64_t kPrime2 = 0xC2B2AE3D27D4EB4FULL;
  static constexpr uint64_t kPrime3 = 0x165667B19E3779F9ULL;
  static uint64_t Rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
  uint64_t lanes_[4] = {kPrime1, kPrime2, kPrime3, kPrime1 ^ kPrime2};
  uint64_t length_ = 0;
};

}  // namespace flotilla
