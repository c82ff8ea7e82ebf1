#include "shared/core/text.h"

#include <cmath>
#include <limits>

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

TEST(Text, FormatDoubleIsShortestRoundTrip) {
  EXPECT_EQ(FormatDouble(458.654), "458.654");
  EXPECT_EQ(FormatDouble(8.0), "8");
  EXPECT_EQ(FormatDouble(1e-5), "1e-05");
  EXPECT_EQ(FormatDouble(-0.0991347), "-0.0991347");
  EXPECT_EQ(FormatDouble(std::nan("")), "nan");
  EXPECT_EQ(FormatDouble(-std::numeric_limits<double>::infinity()), "-inf");
  for (const double v : {0.1, 1.0 / 3.0, 6.02214076e23, 2.2250738585072014e-308, -1e300}) {
    EXPECT_EQ(ParseDouble(FormatDouble(v)).value(), v) << FormatDouble(v);
  }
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
