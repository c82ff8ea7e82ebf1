#include "daemon/latency_stats.h"

#include <gtest/gtest.h>

#include "daemon/sequence_tracker.h"

namespace longmap::daemon {
namespace {

TEST(LatencyStatsTest, NearestRankPercentilesOfHandComputedSamples) {
  // 1..100 ms shuffled: p50 is the 50th smallest, p99 the 99th, p90 the 90th.
  std::vector<double> samples;
  for (int i = 100; i >= 1; --i) samples.push_back(static_cast<double>(i));
  const LatencySummary s = Summarize(samples);
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.p50_ms, 50.0);
  EXPECT_EQ(s.p90_ms, 90.0);
  EXPECT_EQ(s.p99_ms, 99.0);
  EXPECT_EQ(s.max_ms, 100.0);
  EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
}

TEST(LatencyStatsTest, SmallSetsReportSamplesThatHappened) {
  // n = 3: ranks ceil(1.5) = 2, ceil(2.97) = 3.
  const LatencySummary s = Summarize({7.0, 1.0, 4.0});
  EXPECT_EQ(s.p50_ms, 4.0);
  EXPECT_EQ(s.p99_ms, 7.0);
  const LatencySummary empty = Summarize({});
  EXPECT_EQ(empty.count, 0u);
  EXPECT_EQ(empty.p99_ms, 0.0);
}

TEST(LatencyStatsTest, RecorderAndJson) {
  LatencyRecorder recorder;
  recorder.Add(2.0);
  recorder.Add(4.0);
  const nlohmann::json j = ToJson(recorder.Summary());
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["p50"], 2.0);
  EXPECT_EQ(j["max"], 4.0);
  EXPECT_EQ(j["mean"], 3.0);
}

TEST(SequenceTrackerTest, CountsExactlyTheSkippedSequenceNumbers) {
  SequenceTracker t;
  EXPECT_EQ(t.Observe(1), 0u);
  EXPECT_EQ(t.Observe(2), 0u);
  EXPECT_EQ(t.Observe(5), 2u);  // 3 and 4 lost
  EXPECT_EQ(t.Observe(6), 0u);
  EXPECT_EQ(t.Observe(10), 3u);
  EXPECT_EQ(t.received(), 5u);
  EXPECT_EQ(t.dropped(), 5u);
  // A publisher restart (sequence going back) is not a drop.
  EXPECT_EQ(t.Observe(1), 0u);
  EXPECT_EQ(t.dropped(), 5u);
}

TEST(SequenceTrackerTest, LossBeforeTheFirstReceivedSampleCounts) {
  SequenceTracker t;
  EXPECT_EQ(t.Observe(4), 3u);
  EXPECT_EQ(t.dropped(), 3u);
}

}  // namespace
}  // namespace longmap::daemon
