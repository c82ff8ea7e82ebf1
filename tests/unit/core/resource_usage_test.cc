#include "shared/core/resource_usage.h"

#include <vector>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

TEST(PercentileTest, NearestRankReturnsAValueThatOccurred) {
  // n = 10: the p50 is the 5th smallest, the p99 the 10th (ceil(9.9)), the p0 the smallest.
  const std::vector<double> v = {7, 1, 9, 3, 5, 2, 8, 4, 10, 6};
  EXPECT_EQ(Percentile(v, 0.5), 5);
  EXPECT_EQ(Percentile(v, 0.99), 10);
  EXPECT_EQ(Percentile(v, 0.9), 9);
  EXPECT_EQ(Percentile(v, 0.0), 1);
  EXPECT_EQ(Percentile(v, 1.0), 10);
  EXPECT_EQ(Percentile(v, 1.5), 10);  // clamped
  EXPECT_EQ(Percentile({}, 0.5), 0.0);
  EXPECT_EQ(Percentile({42.0}, 0.99), 42.0);
}

TEST(ResourceUsageTest, PeakRssGrowsWithTouchedMemoryAndThreadCpuTimeAdvancesWithWork) {
  const double before_mb = PeakRssMb();
  EXPECT_GT(before_mb, 0.0);
  std::vector<char> block(size_t{64} << 20, 1);  // 64 MiB, every page written
  volatile char sink = block[block.size() / 2];
  (void)sink;
  EXPECT_GE(PeakRssMb(), before_mb + 48.0);

  const TimeNs cpu0 = ThreadCpuNs();
  volatile double x = 0.0;
  for (int i = 0; i < 20'000'000; ++i) x = x + 1e-9 * i;
  EXPECT_GT(ThreadCpuNs(), cpu0);
}

}  // namespace
}  // namespace longmap::core
