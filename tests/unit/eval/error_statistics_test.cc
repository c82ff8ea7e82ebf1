#include "shared/eval/error_statistics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace longmap::eval {
namespace {

TEST(ErrorStatisticsTest, OddCountByHand) {
  // e = {3, 1, 4, 1, 5}: sum 14, sum e^2 52, deviations from 2.8: 0.2 -1.8 1.2 -1.8 2.2.
  const ErrorStatistics s = ComputeErrorStatistics({3, 1, 4, 1, 5});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 2.8);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(52.0 / 5.0));
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt((0.04 + 3.24 + 1.44 + 3.24 + 4.84) / 5.0));  // 1.6, ddof 0
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
}

TEST(ErrorStatisticsTest, EvenCountMedianIsTheMeanOfTheMiddleTwo) {
  const ErrorStatistics s = ComputeErrorStatistics({4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
}

TEST(ErrorStatisticsTest, EmptyIsAllZero) {
  const ErrorStatistics s = ComputeErrorStatistics({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.rmse, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

}  // namespace
}  // namespace longmap::eval
