#include "drivers/replay/playback_schedule.h"

#include <atomic>

#include <gtest/gtest.h>

#include "drivers/sensor_source.h"

namespace longmap::drivers::replay {
namespace {

TEST(PlaybackScheduleTest, DeadlinesScaleByTheRateAndStampsMapBackExactly) {
  PlaybackSchedule schedule(/*rate=*/4.0, /*restamp_to_host=*/true);
  EXPECT_FALSE(schedule.SourceTimeNs(0).has_value());  // not anchored yet
  EXPECT_FALSE(schedule.StampNs(0).has_value());
  const core::TimeNs t0 = 1'500'000'000'000'000'000, host0 = 7'000'000'000;
  schedule.Anchor(t0, host0);
  // 2 s of source time at rate 4 is due 0.5 s after the anchor.
  EXPECT_EQ(schedule.Deadline(t0 + 2 * core::kNsPerSecond), host0 + core::kNsPerSecond / 2);
  EXPECT_EQ(schedule.StampNs(t0 + 2 * core::kNsPerSecond), host0 + core::kNsPerSecond / 2);
  EXPECT_EQ(schedule.SourceTimeNs(host0 + core::kNsPerSecond / 2), t0 + 2 * core::kNsPerSecond);
}

TEST(PlaybackScheduleTest, RateOneAndZeroShiftWithoutRoundingAndNoRestampIsTheIdentity) {
  for (const double rate : {1.0, 0.0}) {
    PlaybackSchedule schedule(rate, true);
    const core::TimeNs t0 = 1'500'000'000'000'000'001, host0 = 123;
    schedule.Anchor(t0, host0);
    EXPECT_EQ(schedule.Deadline(t0 + 987'654'321), host0 + 987'654'321) << rate;
    EXPECT_EQ(schedule.SourceTimeNs(host0 + 987'654'321), t0 + 987'654'321) << rate;
  }
  PlaybackSchedule identity(2.0, /*restamp_to_host=*/false);
  EXPECT_EQ(identity.SourceTimeNs(42), 42);  // before and after anchoring
  identity.Anchor(1000, 5);
  EXPECT_EQ(identity.StampNs(42), 42);
}

TEST(PlaybackScheduleTest, SleepsInSlicesToTheDeadlineAndStopsWhenAsked) {
  FakeReplayClock clock(0);
  std::atomic<bool> stop{false};
  EXPECT_TRUE(SleepUntilOrStopped(&clock, 25, /*max_slice_ns=*/10, stop));
  EXPECT_EQ(clock.NowNs(), 25);
  EXPECT_EQ(clock.sleep_targets(), (std::vector<core::TimeNs>{10, 20, 25}));
  stop = true;
  EXPECT_FALSE(SleepUntilOrStopped(&clock, 100, 10, stop));
  EXPECT_EQ(clock.NowNs(), 25);
}

TEST(TakeHealthChangesTest, ReportsEachChangeOnceAndRemembersIt) {
  std::vector<StreamStatus> streams(2);
  streams[0].name = "cam0";
  streams[1].name = "imu0";
  std::vector<StreamHealth> notified(2, StreamHealth::kStopped);
  EXPECT_TRUE(TakeHealthChanges(streams, &notified).empty());
  streams[1].health = StreamHealth::kDegraded;
  const std::vector<HealthChange> changes = TakeHealthChanges(streams, &notified);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].stream, "imu0");
  EXPECT_EQ(changes[0].health, StreamHealth::kDegraded);
  EXPECT_TRUE(TakeHealthChanges(streams, &notified).empty());
}

}  // namespace
}  // namespace longmap::drivers::replay
