#include "common/checksum.h"

#include <gtest/gtest.h>

#include <vector>

namespace flotilla {
namespace {

uint64_t Of(const std::vector<unsigned char>& v) {
  Checksum c;
  c.Add(v.data(), v.size());
  return c.value();
}

TEST(ChecksumTest, EveryFlippedBitOrTruncationChangesIt) {
  std::vector<unsigned char> data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<unsigned char>(i * 7 + 3);
  const uint64_t base = Of(data);
  for (size_t byte : {0u, 31u, 32u, 500u, 999u}) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<unsigned char> d = data;
      d[byte] ^= static_cast<unsigned char>(1u << bit);
      EXPECT_NE(Of(d), base) << byte << ":" << bit;
    }
  }
  std::vector<unsigned char> shorter(data.begin(), data.end() - 1);
  EXPECT_NE(Of(shorter), base);
  EXPECT_EQ(Of(data), base);
}

}  // namespace
}  // namespace flotilla
