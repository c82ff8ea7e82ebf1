// ReplaySource over an ASL folder written in the test: every frame and IMU sample, in order, with
// the recorded data; pacing against absolute deadlines on a fake clock; the stamp <-> recording
// time mapping; looping; bounded prefetch; a frame that fails to load; and, on the real clock,
// the mean delivery jitter at rate 1 (printed, never asserted).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "drivers/replay/asl_replay_data.h"
#include "drivers/replay/replay_source.h"
#include "tests/unit/drivers/replay_test_data.h"

namespace longmap::drivers::replay {
namespace {

using testing::CollectingSink;
using testing::Delivered;

class ReplaySourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_replay_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    session_ = testing::MakeSession();
    ASSERT_TRUE(testing::WriteAslSession(dir_.string(), session_).ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<AslReplayData> Data() {
    auto data = AslReplayData::Open(dir_.string());
    EXPECT_TRUE(data.ok()) << data.status().ToString();
    return std::move(data).value();
  }

  std::filesystem::path dir_;
  testing::TestSession session_;
};

// Runs a replay to its end and returns what the sink saw.
std::vector<Delivered> RunToEnd(ReplaySource& source, CollectingSink& sink) {
  EXPECT_TRUE(source.Start(&sink).ok());
  EXPECT_TRUE(source.WaitUntilFinished(30 * core::kNsPerSecond));
  source.Stop();
  return sink.items();
}

TEST_F(ReplaySourceTest, RateZeroDeliversEveryFrameAndImuSampleInOrderWithTheRecordedData) {
  ReplayOptions options;
  options.rate = 0.0;
  options.restamp_to_host = false;
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  const std::vector<Delivered> got = RunToEnd(source, sink);
  const std::vector<Delivered> want = testing::ExpectedStream(session_);
  ASSERT_EQ(got.size(), want.size());  // 100 IMU samples + 2 x 10 frames
  ASSERT_EQ(want.size(), 120u);
  for (size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got[i], want[i]) << "item " << i << " at " << want[i].t_ns;
  }
  EXPECT_TRUE(source.finished());
  const std::vector<StreamStatus> status = source.Status();
  ASSERT_EQ(status.size(), 3u);
  EXPECT_EQ(status[0].name, "cam0");
  EXPECT_EQ(status[1].name, "cam1");
  EXPECT_EQ(status[2].name, "imu0");
  EXPECT_EQ(status[0].counters.frames, 10u);
  EXPECT_EQ(status[1].counters.frames, 10u);
  EXPECT_EQ(status[2].counters.frames, 100u);
  for (const StreamStatus& s : status) {
    EXPECT_EQ(s.counters.drops, 0u);
    EXPECT_EQ(s.counters.errors, 0u);
    EXPECT_EQ(s.health, StreamHealth::kStopped);
  }
  // Each stream announced streaming at Start and stopped at the end of the data.
  const auto changes = sink.health_changes();
  ASSERT_EQ(changes.size(), 6u);
  EXPECT_EQ(changes[0], std::make_pair(std::string("cam0"), StreamHealth::kStreaming));
  EXPECT_EQ(changes[5], std::make_pair(std::string("imu0"), StreamHealth::kStopped));
  EXPECT_EQ(source.timing().paced, 0u);  // rate 0 never sleeps
}

TEST_F(ReplaySourceTest, RestampedStampsKeepTheRecordingsRelativeTimingAndMapBack) {
  ReplayOptions options;
  options.rate = 0.0;
  options.restamp_to_host = true;
  FakeReplayClock clock(5'000'000'000);
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  EXPECT_FALSE(source.RecordingTimeNs(0).has_value());  // no anchor before the first publication
  CollectingSink sink;
  const std::vector<Delivered> got = RunToEnd(source, sink);
  const std::vector<Delivered> want = testing::ExpectedStream(session_);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    // Anchored at the fake clock's time when the first item went out.
    EXPECT_EQ(got[i].t_ns - 5'000'000'000, want[i].t_ns - want[0].t_ns) << i;
    EXPECT_EQ(source.RecordingTimeNs(got[i].t_ns), want[i].t_ns) << i;
    EXPECT_EQ(source.StampNs(want[i].t_ns), got[i].t_ns) << i;
  }
  EXPECT_TRUE(clock.sleep_targets().empty());
}

TEST_F(ReplaySourceTest, LoopsPlayTheRecordingAgainWithTimeAndSequencesStillIncreasing) {
  ReplayOptions options;
  options.rate = 0.0;
  options.restamp_to_host = true;
  options.loops = 3;
  FakeReplayClock clock(5'000'000'000);
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  // 100 IMU samples 5 ms apart: a span of 495 ms, plus one 20 Hz camera frame period.
  ASSERT_EQ(session_.rig.cameras[0].rate_hz, 20.0);
  const core::TimeNs period_ns = 545 * core::kNsPerMillisecond;
  EXPECT_EQ(source.loop_period_ns(), period_ns);
  CollectingSink sink;
  const std::vector<Delivered> got = RunToEnd(source, sink);
  const std::vector<Delivered> once = testing::ExpectedStream(session_);
  const size_t frames_per_loop = session_.frames[0].size();
  ASSERT_EQ(got.size(), 3 * once.size());
  for (size_t i = 0; i < got.size(); ++i) {
    const size_t loop = i / once.size();
    Delivered want = once[i % once.size()];
    want.t_ns += static_cast<core::TimeNs>(loop) * period_ns;
    if (want.is_frame) want.sequence += loop * frames_per_loop;
    Delivered seen = got[i];
    seen.t_ns = *source.RecordingTimeNs(seen.t_ns);  // the looped timeline
    ASSERT_EQ(seen, want) << "item " << i << " (loop " << loop << ")";
    if (i > 0) {
      EXPECT_GE(got[i].t_ns, got[i - 1].t_ns) << i;  // ties: cam0 and cam1
    }
  }
  EXPECT_EQ(source.loops_started(), 3);
  for (const StreamStatus& s : source.Status()) EXPECT_EQ(s.counters.drops, 0u) << s.name;
  EXPECT_EQ(source.Status()[0].counters.frames, 3 * frames_per_loop);
}

TEST_F(ReplaySourceTest, FastRateSleepsToAbsoluteDeadlinesOnTheFakeClock) {
  ReplayOptions options;
  options.rate = 20.0;
  options.restamp_to_host = true;
  options.max_sleep_slice_ns = 1'000'000;  // 1 ms slices: deadlines 2.5 ms apart take several
  const core::TimeNs host0_ns = 7'000'000'000;
  FakeReplayClock clock(host0_ns);
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  const std::vector<Delivered> got = RunToEnd(source, sink);
  const std::vector<Delivered> want = testing::ExpectedStream(session_);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    // deadline(t) = host0 + (t - t0) / R, exact here: every time is a multiple of 20 ns.
    const core::TimeNs deadline_ns = host0_ns + (want[i].t_ns - want[0].t_ns) / 20;
    ASSERT_EQ(got[i].t_ns, deadline_ns) << i;
    EXPECT_EQ(source.RecordingTimeNs(got[i].t_ns), want[i].t_ns) << i;
    EXPECT_EQ(got[i].pixels, want[i].pixels);
  }
  // The clock only ever moved by sleeping, in slices no longer than 1 ms, and never past the
  // last deadline; the run took (t_last - t0) / 20 of fake time.
  const std::vector<core::TimeNs>& targets = clock.sleep_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_TRUE(std::is_sorted(targets.begin(), targets.end()));
  for (size_t i = 1; i < targets.size(); ++i) EXPECT_LE(targets[i] - targets[i - 1], 1'000'000);
  EXPECT_EQ(clock.NowNs(), got.back().t_ns);
  const ReplayTiming timing = source.timing();
  EXPECT_EQ(timing.paced, want.size());
  EXPECT_EQ(timing.late, 0u);
  EXPECT_EQ(timing.max_lateness_ns, 0);
}

TEST_F(ReplaySourceTest, LateSinkDoesNotShiftTheScheduleAndIsReported) {
  ReplayOptions options;
  options.rate = 1.0;
  options.late_threshold_ns = 0;
  FakeReplayClock clock(0);
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  // The 10th item's sink call takes 40 ms of (fake) time: the items due meanwhile go out late,
  // the ones after keep their deadlines.
  std::atomic<int> calls{0};
  sink.on_item = [&](const Delivered&) {
    if (++calls == 10) clock.AdvanceNs(40'000'000);
  };
  const std::vector<Delivered> got = RunToEnd(source, sink);
  const std::vector<Delivered> want = testing::ExpectedStream(session_);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].t_ns, want[i].t_ns - want[0].t_ns) << i;  // stamps are the schedule
  }
  const ReplayTiming timing = source.timing();
  EXPECT_GT(timing.late, 0u);
  // The 40 ms stall makes the next item ~40 ms late, less its own gap to the stalled one.
  EXPECT_GT(timing.max_lateness_ns, 30'000'000);
  EXPECT_LE(timing.max_lateness_ns, 40'000'000);
  EXPECT_EQ(clock.NowNs(), got.back().t_ns);  // the end is on schedule again
}

// A ReplayData that counts loads and can fail one frame.
class InstrumentedData final : public ReplayData {
 public:
  InstrumentedData(std::unique_ptr<ReplayData> inner, int fail_camera, size_t fail_frame)
      : inner_(std::move(inner)), fail_camera_(fail_camera), fail_frame_(fail_frame) {}
  std::string Describe() const override { return inner_->Describe(); }
  const sensors::Rig& rig() const override { return inner_->rig(); }
  const std::vector<sensors::ImuSample>& imu() const override { return inner_->imu(); }
  size_t num_cameras() const override { return inner_->num_cameras(); }
  size_t num_frames(size_t c) const override { return inner_->num_frames(c); }
  core::Expected<ReplayImage> LoadFrame(size_t c, size_t i) override {
    ++loads_[c];
    if (static_cast<int>(c) == fail_camera_ && i == fail_frame_) {
      return core::Corrupt("cam" + std::to_string(c) + " frame " + std::to_string(i) + ": broken");
    }
    return inner_->LoadFrame(c, i);
  }
  std::atomic<size_t> loads_[2] = {0, 0};

 private:
  std::unique_ptr<ReplayData> inner_;
  int fail_camera_;
  size_t fail_frame_;
};

TEST_F(ReplaySourceTest, PrefetchStaysWithinItsBound) {
  ReplayOptions options;
  options.rate = 0.0;
  options.prefetch_frames = 2;
  auto data = std::make_unique<InstrumentedData>(Data(), -1, 0);
  InstrumentedData* instrumented = data.get();
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(std::move(data), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  size_t delivered[2] = {0, 0};
  size_t max_ahead = 0;
  sink.on_item = [&](const Delivered& d) {
    if (!d.is_frame) return;
    ++delivered[d.camera];
    // Give the prefetcher every chance to run ahead.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const size_t ahead = instrumented->loads_[d.camera] - delivered[d.camera];
    max_ahead = std::max(max_ahead, ahead);
  };
  RunToEnd(source, sink);
  EXPECT_EQ(delivered[0], 10u);
  EXPECT_EQ(delivered[1], 10u);
  // At most prefetch_frames waiting, plus the one popped for delivery being replaced.
  EXPECT_LE(max_ahead, 2u);
  EXPECT_GE(max_ahead, 1u);  // it did load ahead
}

TEST_F(ReplaySourceTest, FrameThatFailsToLoadIsSkippedAndCounted) {
  ReplayOptions options;
  options.rate = 0.0;
  options.restamp_to_host = false;
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(std::make_unique<InstrumentedData>(Data(), 1, 3), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  const std::vector<Delivered> got = RunToEnd(source, sink);
  std::vector<Delivered> want = testing::ExpectedStream(session_);
  std::erase_if(want, [](const Delivered& d) { return d.is_frame && d.camera == 1 && d.sequence == 3; });
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << i;
  const std::vector<StreamStatus> status = source.Status();
  EXPECT_EQ(status[1].counters.frames, 9u);
  EXPECT_EQ(status[1].counters.drops, 1u);
  EXPECT_EQ(status[1].counters.errors, 1u);
  EXPECT_EQ(status[1].last_error, "corrupt: cam1 frame 3: broken");
  EXPECT_EQ(status[0].counters.drops, 0u);
}

TEST_F(ReplaySourceTest, StopInTheMiddleOfAPacedReplayReturnsAndDeliversNoMore) {
  ReplayOptions options;
  options.rate = 1.0;  // real clock: 0.5 s of data
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  while (sink.size() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  source.Stop();
  const size_t after_stop = sink.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(sink.size(), after_stop);
  EXPECT_LT(after_stop, 120u);
  EXPECT_FALSE(source.finished());
  EXPECT_EQ(source.Status()[0].health, StreamHealth::kStopped);
  EXPECT_EQ(source.Start(&sink).code(), core::StatusCode::kFailedPrecondition);
}

// Measures, does not assert: the mean delivery jitter of a real-time replay (publication time
// minus deadline, seen by the sink) over 0.5 s of data, 120 items.
TEST_F(ReplaySourceTest, RealTimeReplayJitterIsMeasured) {
  ReplayOptions options;
  options.rate = 1.0;
  options.restamp_to_host = true;  // stamp = deadline on CLOCK_MONOTONIC
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(Data(), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  double sum_ns = 0.0;
  core::TimeNs max_ns = 0;
  int n = 0;
  sink.on_item = [&](const Delivered& d) {
    const core::TimeNs late_ns = core::MonotonicClock::Instance().NowNs() - d.t_ns;
    sum_ns += static_cast<double>(late_ns);
    max_ns = std::max(max_ns, late_ns);
    ++n;
  };
  const std::vector<Delivered> got = RunToEnd(source, sink);
  ASSERT_EQ(got.size(), 120u);
  for (size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i].t_ns, got[i - 1].t_ns);
  const ReplayTiming timing = source.timing();
  std::printf("{\"replay_jitter\": {\"items\": %d, \"sink_mean_us\": %.1f, \"sink_max_us\": %.1f, "
              "\"source_mean_us\": %.1f, \"source_max_us\": %.1f, \"late_over_5ms\": %llu}}\n",
              n, sum_ns / n * 1e-3, static_cast<double>(max_ns) * 1e-3,
              timing.mean_lateness_ns * 1e-3, static_cast<double>(timing.max_lateness_ns) * 1e-3,
              static_cast<unsigned long long>(timing.late));
  RecordProperty("sink_mean_jitter_us", std::to_string(sum_ns / n * 1e-3));
}

TEST_F(ReplaySourceTest, CreateRejectsInvalidOptionsWithTheField) {
  ReplayOptions options;
  options.prefetch_frames = 0;
  const core::Expected<std::unique_ptr<ReplaySource>> source = ReplaySource::Create(Data(), options);
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.status().message(), "replay: prefetch_frames must be >= 1, got 0");
}

TEST(ReplayOptionsTest, InvalidOptionsAreRejectedWithTheField) {
  ReplayOptions options;
  options.rate = -1.0;
  EXPECT_EQ(options.Validate().message(), "replay: rate must be >= 0 (0 = as fast as possible), got -1.000000");
  options = {};
  options.prefetch_frames = 0;
  EXPECT_EQ(options.Validate().message(), "replay: prefetch_frames must be >= 1, got 0");
  options = {};
  options.loops = 0;
  EXPECT_EQ(options.Validate().message(), "replay: loops must be >= 1 (1 = play once), got 0");
  EXPECT_TRUE(ReplayOptions{}.Validate().ok());
}

}  // namespace
}  // namespace longmap::drivers::replay
