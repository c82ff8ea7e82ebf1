#include "shared/core/time.h"

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

TEST(Time, ConversionsRoundToNearestNanosecond) {
  EXPECT_EQ(SecondsToNs(0.3), 300'000'000);
  // An epoch time in seconds only carries double's ~238 ns resolution: why time is int64 ns.
  EXPECT_NEAR(static_cast<double>(SecondsToNs(1403636579.763555584) - 1403636579763555584LL), 0.0,
              512.0);
  EXPECT_DOUBLE_EQ(NsToSeconds(1'500'000'000), 1.5);
  EXPECT_EQ(MillisecondsToNs(2.5), 2'500'000);
  EXPECT_DOUBLE_EQ(NsToMilliseconds(2'500'000), 2.5);
}

TEST(Time, MonotonicClockNeverGoesBack) {
  const Clock& clock = MonotonicClock::Instance();
  TimeNs last = clock.NowNs();
  for (int i = 0; i < 1000; ++i) {
    const TimeNs now = clock.NowNs();
    EXPECT_GE(now, last);
    last = now;
  }
}

TEST(Time, ManualClockMovesOnlyWhenTold) {
  ManualClock clock(100);
  EXPECT_EQ(clock.NowNs(), 100);
  clock.AdvanceNs(50);
  EXPECT_EQ(clock.NowNs(), 150);
  clock.SetNs(7);
  EXPECT_EQ(clock.NowNs(), 7);
}

}  // namespace
}  // namespace longmap::core
