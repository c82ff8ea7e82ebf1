#include "daemon/latency_stats.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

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

TEST(LatencyStatsTest, RecorderGivesTheExactSummaryWhenEverySampleHasItsBin) {
  // 1..100 ms: 1 ms apart, far wider than a bin (<= 0.8% of 100 ms), so each sample is its bin's
  // largest and the histogram's nearest-rank percentiles are the exact ones.
  LatencyRecorder recorder;
  std::vector<double> samples;
  for (int i = 100; i >= 1; --i) {
    samples.push_back(static_cast<double>(i));
    recorder.Add(static_cast<double>(i));
  }
  const LatencySummary exact = Summarize(samples);
  const LatencySummary binned = recorder.Summary();
  EXPECT_EQ(binned.count, exact.count);
  EXPECT_EQ(binned.p50_ms, exact.p50_ms);
  EXPECT_EQ(binned.p90_ms, exact.p90_ms);
  EXPECT_EQ(binned.p99_ms, exact.p99_ms);
  EXPECT_EQ(binned.max_ms, exact.max_ms);
  EXPECT_DOUBLE_EQ(binned.mean_ms, exact.mean_ms);
}

TEST(LatencyStatsTest, RecorderPercentilesAreSamplesWithinOneBinAboveTheExactOnes) {
  // Log-uniform latencies from 10 us to 20 s (past the last bin's start at 16.7 s): each
  // reported percentile is a sample that happened, >= the exact nearest-rank one and above it
  // by less than the documented resolution (1 us below 0.256 ms, else 1/128, + 1 us rounding).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> log10_ms(-2.0, std::log10(20000.0));
  for (const int n : {1, 7, 100, 5000}) {
    LatencyRecorder recorder;
    std::vector<double> samples;
    for (int i = 0; i < n; ++i) {
      const double ms = std::pow(10.0, log10_ms(rng));
      samples.push_back(ms);
      recorder.Add(ms);
    }
    const LatencySummary exact = Summarize(samples);
    const LatencySummary binned = recorder.Summary();
    EXPECT_EQ(binned.count, static_cast<size_t>(n));
    EXPECT_EQ(binned.max_ms, exact.max_ms);
    EXPECT_NEAR(binned.mean_ms, exact.mean_ms, 1e-9 * exact.mean_ms);
    for (const auto& [p, p_exact] : {std::pair{binned.p50_ms, exact.p50_ms},
                                     {binned.p90_ms, exact.p90_ms},
                                     {binned.p99_ms, exact.p99_ms}}) {
      EXPECT_NE(std::find(samples.begin(), samples.end(), p), samples.end()) << p;
      EXPECT_GE(p, p_exact);
      const double resolution_ms = p_exact < 16711.68 ? std::max(0.001, p_exact / 128.0) + 0.001
                                                      : exact.max_ms;  // the open last bin
      EXPECT_LE(p - p_exact, resolution_ms) << "n " << n << ", exact " << p_exact;
    }
  }
}

TEST(LatencyStatsTest, BinsGrowMonotonicallyAndAreNeverWiderThanTheResolution) {
  EXPECT_EQ(LatencyRecorder::BinOf(0.0), 0);
  EXPECT_EQ(LatencyRecorder::BinOf(-1.0), 0);  // a clock step
  EXPECT_EQ(LatencyRecorder::BinOf(0.255), 255);
  EXPECT_EQ(LatencyRecorder::BinOf(0.256), 256);
  EXPECT_EQ(LatencyRecorder::BinOf(1e6), LatencyRecorder::kNumBins - 1);
  int previous = 0;
  double bin_start_ms = 0.0;
  for (double ms = 0.0005; ms < 16000.0; ms *= 1.0005) {
    const int bin = LatencyRecorder::BinOf(ms);
    ASSERT_GE(bin, previous) << ms;
    ASSERT_LT(bin, LatencyRecorder::kNumBins);
    if (bin != previous) bin_start_ms = ms;
    EXPECT_LE(ms - bin_start_ms, std::max(0.001, ms / 128.0) + 1e-9) << ms;
    previous = bin;
  }
}

TEST(LatencyStatsTest, RecorderMemoryDoesNotGrowWithTheSamples) {
  // Fixed arrays: what a month of samples costs is what the first one did.
  static_assert(sizeof(LatencyRecorder) < 40 * 1024);
  LatencyRecorder recorder;
  for (int i = 0; i < 1'000'000; ++i) recorder.Add(1.0 + (i % 1000) * 0.01);
  EXPECT_EQ(recorder.count(), 1'000'000u);
  EXPECT_EQ(recorder.Summary().max_ms, 1.0 + 999 * 0.01);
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
