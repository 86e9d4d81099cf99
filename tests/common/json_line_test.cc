#include "common/json_line.h"

#include <gtest/gtest.h>

#include <cmath>

namespace flotilla {
namespace {

TEST(JsonLineTest, WritesOneFlatObjectWithEscapedStrings) {
  JsonLine j;
  j.Add("name", "a\"b\\c\n").Add("n", 3).Add("x", 0.5).Add("ok", true);
  EXPECT_EQ(j.str(), R"({"name":"a\"b\\c\n","n":3,"x":0.5,"ok":true})");
}

TEST(JsonLineTest, WritesNonFiniteNumbersAsNull) {
  JsonLine j;
  j.Add("nan", std::nan("")).Add("inf", INFINITY);
  EXPECT_EQ(j.str(), R"({"nan":null,"inf":null})");
}

}  // namespace
}  // namespace flotilla
