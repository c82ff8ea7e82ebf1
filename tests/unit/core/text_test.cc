#include "shared/core/text.h"

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

TEST(Text, SplitAndTrimKeepsEmptyFields) {
  const auto f = SplitAndTrim(" a, b ,,c ", ',');
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "b");
  EXPECT_EQ(f[2], "");
  EXPECT_EQ(f[3], "c");
}

TEST(Text, SplitWhitespaceSkipsRuns) {
  const auto f = SplitWhitespace("  1.0\t2  3\r\n");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[2], "3");
}

TEST(Text, ParseNumbersStrictly) {
  EXPECT_DOUBLE_EQ(ParseDouble("1.5e-3").value(), 1.5e-3);
  EXPECT_DOUBLE_EQ(ParseDouble("-2").value(), -2.0);
  EXPECT_EQ(ParseInt64("1403636579763555584").value(), 1403636579763555584LL);
  EXPECT_FALSE(ParseDouble("").ok());
  EXPECT_FALSE(ParseDouble("1.5x").ok());
  EXPECT_FALSE(ParseDouble("nan").ok());
  EXPECT_FALSE(ParseInt64("12.0").ok());
  EXPECT_FALSE(ParseInt64("99999999999999999999").ok());
  EXPECT_EQ(ParseDouble("abc").status().message(), "expected a finite number, got 'abc'");
}

}  // namespace
}  // namespace longmap::core
