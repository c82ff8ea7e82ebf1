// The simulator as a live source (drivers/sim): the frames and IMU samples it delivers are those
// `longmap sim city` writes (PNGs decoded and compared pixel for pixel, IMU csv values bit for
// bit); delivery is in time order with the IMU first; at rate R on a fake clock, frames the
// renderer did not finish by their deadline are dropped and counted exactly while the IMU stays on
// its schedule; Stop() in the middle returns; `source: sim` configs parse, and bad keys fail
// naming the file and the key.
//
// The paced tests are deterministic although rendering runs on its own thread: the fake clock
// only moves when the publisher sleeps, and the sink (on the publisher's thread) waits after each
// item until the renderer has caught up with the next frame due, unless the test holds that
// frame back on purpose.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "drivers/sim/sim_source.h"
#include "drivers/source_config.h"
#include "shared/io/asl_dataset.h"
#include "shared/sim/city_dataset.h"
#include "shared/sim/sim_rig.h"
#include "tests/testing/temp_dir_test.h"
#include "tests/unit/drivers/replay_test_data.h"

namespace longmap::drivers::sim {
namespace {

using replay::FakeReplayClock;
using replay::testing::CollectingSink;
using replay::testing::Delivered;

constexpr core::TimeNs kT0Ns = 1'500'000'000'000'000'000;
constexpr core::TimeNs kImuPeriodNs = 5 * core::kNsPerMillisecond;     // 200 Hz
constexpr core::TimeNs kFramePeriodNs = 50 * core::kNsPerMillisecond;  // 20 Hz, on IMU ticks
constexpr int kWidth = 8;
constexpr int kHeight = 6;

// A session with tiny images that encode (frame, camera, pixel), IMU values that encode their
// index, and a renderer that can hold chosen frames back: frame k in `held` does not finish
// until Release(k).
class FakeFrames final : public SimFrames {
 public:
  FakeFrames(bool stereo, double duration_s, std::set<size_t> held = {})
      : rig_(longmap::sim::DefaultSimRig(stereo)), held_(std::move(held)) {
    const core::TimeNs end_ns = kT0Ns + core::SecondsToNs(duration_s);
    for (core::TimeNs t = kT0Ns; t <= end_ns; t += kImuPeriodNs) {
      sensors::ImuSample s;
      s.t_ns = t;
      const double i = static_cast<double>(imu_.size());
      s.accel_mps2 = Eigen::Vector3d(i, 0.5 * i, -i);
      s.gyro_radps = Eigen::Vector3d(0.01 * i, 1.0, 2.0);
      imu_.push_back(s);
    }
    for (core::TimeNs t = kT0Ns; t <= end_ns; t += kFramePeriodNs) times_.push_back(t);
  }

  static uint8_t Pixel(size_t frame, size_t camera, int x, int y) {
    return static_cast<uint8_t>((frame * 7 + camera * 31 + static_cast<size_t>(x + y * kWidth)) &
                                0xff);
  }

  std::string Describe() const override { return "fake sim"; }
  const sensors::Rig& rig() const override { return rig_; }
  const std::vector<sensors::ImuSample>& imu() const override { return imu_; }
  const std::vector<core::TimeNs>& frame_times() const override { return times_; }
  const io::Trajectory& ground_truth() const override { return ground_truth_; }

  std::vector<cv::Mat> Render(size_t index) override {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      started_.push_back(index);
      if (held_.count(index) != 0) {
        blocked_on_ = static_cast<int64_t>(index);
        changed_.wait(lock, [&] { return released_.count(index) != 0; });
      }
    }
    std::vector<cv::Mat> images;
    for (size_t c = 0; c < rig_.cameras.size(); ++c) {
      cv::Mat image(kHeight, kWidth, CV_8UC1);
      for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) image.at<uint8_t>(y, x) = Pixel(index, c, x, y);
      }
      images.push_back(image);
    }
    return images;
  }

  // From here on the frame counts as not held, even before the renderer wakes up.
  void Release(size_t index) {
    std::lock_guard<std::mutex> lock(mutex_);
    released_.insert(index);
    if (blocked_on_ == static_cast<int64_t>(index)) blocked_on_ = -1;
    changed_.notify_all();
  }
  void ReleaseAll() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_.insert(held_.begin(), held_.end());
    blocked_on_ = -1;
    changed_.notify_all();
  }
  int64_t blocked_on() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return blocked_on_;
  }
  std::vector<size_t> started() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return started_;
  }

 private:
  sensors::Rig rig_;
  std::vector<sensors::ImuSample> imu_;
  std::vector<core::TimeNs> times_;
  io::Trajectory ground_truth_;
  std::set<size_t> held_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::set<size_t> released_;
  std::vector<size_t> started_;
  int64_t blocked_on_ = -1;
};

// Makes a paced run deterministic (see the file comment): releases held frame k once the
// publisher has passed frame release_after[k], then waits until the renderer has finished the
// next frame due, or is held.
void SyncWithRenderer(SimSource* source, FakeFrames* frames, CollectingSink* sink,
                      std::map<size_t, size_t> release_after) {
  sink->on_item = [source, frames, release_after](const Delivered& d) mutable {
    const std::vector<core::TimeNs>& times = frames->frame_times();
    const core::TimeNs t_ns = source->SessionTimeNs(d.t_ns).value();
    // The next frame the publisher will deliver or drop.
    const size_t next =
        d.is_frame ? static_cast<size_t>(d.sequence) + 1
                   : static_cast<size_t>(std::lower_bound(times.begin(), times.end(), t_ns) -
                                         times.begin());
    for (auto it = release_after.begin(); it != release_after.end();) {
      if (t_ns > times[it->second]) {
        frames->Release(it->first);
        it = release_after.erase(it);
      } else {
        ++it;
      }
    }
    if (next >= times.size()) return;
    while (true) {
      const SimTiming timing = source->timing();
      if (timing.frames_rendered + timing.frames_not_rendered > next) return;
      const int64_t held = frames->blocked_on();
      if (held >= 0 && static_cast<size_t>(held) <= next) return;
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  };
}

std::vector<Delivered> RunToEnd(SimSource& source, CollectingSink& sink) {
  EXPECT_TRUE(source.Start(&sink).ok());
  EXPECT_TRUE(source.WaitUntilFinished(60 * core::kNsPerSecond));
  source.Stop();
  return sink.items();
}

TEST(SimSourceTest, RateZeroDeliversEverythingInTimeOrderWithTheImuBeforeTheFrameItPrecedes) {
  auto owned = std::make_unique<FakeFrames>(/*stereo=*/true, /*duration_s=*/1.0);
  FakeFrames* frames = owned.get();
  SimSourceOptions options;
  options.rate = 0.0;
  FakeReplayClock clock(777 * core::kNsPerSecond);
  core::Expected<std::unique_ptr<SimSource>> created_source =
      SimSource::Create(std::move(owned), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  SimSource& source = **created_source;
  CollectingSink sink;
  const std::vector<Delivered> items = RunToEnd(source, sink);

  // Hand-built expectation: IMU samples and frames merged by time, IMU first at equal times
  // (every frame time is an IMU tick), then cam0, cam1; stamps = host0 + (t - t0).
  std::vector<Delivered> expected;
  size_t f = 0;
  for (size_t i = 0; i <= frames->imu().size(); ++i) {
    const core::TimeNs t_imu =
        i < frames->imu().size() ? frames->imu()[i].t_ns : std::numeric_limits<core::TimeNs>::max();
    while (f < frames->frame_times().size() && frames->frame_times()[f] < t_imu) {
      for (int c = 0; c < 2; ++c) {
        Delivered d;
        d.is_frame = true;
        d.camera = c;
        d.sequence = f;
        d.t_ns = 777 * core::kNsPerSecond + frames->frame_times()[f] - kT0Ns;
        d.width = kWidth;
        d.height = kHeight;
        for (int y = 0; y < kHeight; ++y) {
          for (int x = 0; x < kWidth; ++x) d.pixels.push_back(FakeFrames::Pixel(f, c, x, y));
        }
        expected.push_back(d);
      }
      ++f;
    }
    if (i == frames->imu().size()) break;
    Delivered d;
    d.t_ns = 777 * core::kNsPerSecond + t_imu - kT0Ns;
    d.accel_mps2 = frames->imu()[i].accel_mps2;
    d.gyro_radps = frames->imu()[i].gyro_radps;
    expected.push_back(d);
    // A frame at this IMU time follows it.
    while (f < frames->frame_times().size() && frames->frame_times()[f] == t_imu) {
      for (int c = 0; c < 2; ++c) {
        Delivered fd;
        fd.is_frame = true;
        fd.camera = c;
        fd.sequence = f;
        fd.t_ns = d.t_ns;
        fd.width = kWidth;
        fd.height = kHeight;
        for (int y = 0; y < kHeight; ++y) {
          for (int x = 0; x < kWidth; ++x) fd.pixels.push_back(FakeFrames::Pixel(f, c, x, y));
        }
        expected.push_back(fd);
      }
      ++f;
    }
  }
  ASSERT_EQ(expected.size(), 201u + 2u * 21u);
  ASSERT_EQ(items.size(), expected.size());
  for (size_t i = 0; i < items.size(); ++i) ASSERT_EQ(items[i], expected[i]) << "item " << i;

  EXPECT_TRUE(source.finished());
  EXPECT_TRUE(clock.sleep_targets().empty());  // rate 0 never sleeps
  EXPECT_EQ(source.SessionTimeNs(777 * core::kNsPerSecond + 123), kT0Ns + 123);
  EXPECT_EQ(source.StampNs(kT0Ns + 50 * core::kNsPerMillisecond),
            777 * core::kNsPerSecond + 50 * core::kNsPerMillisecond);
  for (const StreamStatus& s : source.Status()) {
    EXPECT_EQ(s.health, StreamHealth::kStopped) << s.name;
    EXPECT_EQ(s.counters.drops, 0u) << s.name;
  }
  EXPECT_EQ(source.Status()[0].counters.frames, 21u);
  EXPECT_EQ(source.Status()[2].name, "imu0");
  EXPECT_EQ(source.Status()[2].counters.frames, 201u);
}

TEST(SimSourceTest, LateFramesAreDroppedAndCountedExactlyWhileTheImuKeepsItsSchedule) {
  // Frame 3 finishes just after its deadline (released after the publisher passed it); frames
  // 8 and 9 both finish late (one gap of two frames); frame 14 is held until frame 16 is due, so
  // the renderer then skips 15 and 16 whose deadlines have passed without rendering them.
  auto owned = std::make_unique<FakeFrames>(/*stereo=*/true, /*duration_s=*/1.0,
                                            std::set<size_t>{3, 8, 9, 14});
  FakeFrames* frames = owned.get();
  SimSourceOptions options;
  options.rate = 1.0;
  options.predict_render_time = false;  // render times on a fake clock are meaningless
  const core::TimeNs host0_ns = 5 * core::kNsPerSecond;
  FakeReplayClock clock(host0_ns);
  core::Expected<std::unique_ptr<SimSource>> created_source =
      SimSource::Create(std::move(owned), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  SimSource& source = **created_source;
  CollectingSink sink;
  SyncWithRenderer(&source, frames, &sink, {{3, 3}, {8, 8}, {9, 9}, {14, 16}});
  ASSERT_TRUE(source.Start(&sink).ok());
  EXPECT_TRUE(source.WaitUntilFinished(60 * core::kNsPerSecond));
  frames->ReleaseAll();  // so that a failure cannot leave the renderer held in Stop()
  source.Stop();
  const std::vector<Delivered> items = sink.items();

  const std::set<uint64_t> dropped = {3, 8, 9, 14, 15, 16};
  std::vector<uint64_t> delivered_cam0;
  size_t imu_index = 0;
  core::TimeNs previous_ns = 0;
  for (const Delivered& d : items) {
    EXPECT_GE(d.t_ns, previous_ns);
    previous_ns = d.t_ns;
    if (d.is_frame) {
      EXPECT_EQ(dropped.count(d.sequence), 0u) << "frame " << d.sequence << " was late";
      EXPECT_EQ(d.t_ns, host0_ns + frames->frame_times()[d.sequence] - kT0Ns);
      EXPECT_EQ(d.pixels[5], FakeFrames::Pixel(d.sequence, d.camera, 5, 0));
      if (d.camera == 0) delivered_cam0.push_back(d.sequence);
    } else {
      // Every IMU sample, each stamped exactly with its deadline.
      ASSERT_LT(imu_index, frames->imu().size());
      EXPECT_EQ(d.t_ns, host0_ns + frames->imu()[imu_index].t_ns - kT0Ns) << imu_index;
      EXPECT_EQ(d.accel_mps2, frames->imu()[imu_index].accel_mps2);
      ++imu_index;
    }
  }
  EXPECT_EQ(imu_index, frames->imu().size());
  EXPECT_EQ(delivered_cam0.size(), 21u - dropped.size());

  const std::vector<StreamStatus> status = source.Status();
  ASSERT_EQ(status.size(), 3u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(status[c].counters.frames, 15u) << status[c].name;
    EXPECT_EQ(status[c].counters.drops, 6u) << status[c].name;
    EXPECT_EQ(status[c].counters.sequence_gaps, 3u) << status[c].name;  // {3}, {8, 9}, {14..16}
    EXPECT_NE(status[c].last_error.find("frame 16 at"), std::string::npos) << status[c].last_error;
  }
  EXPECT_EQ(status[2].counters.frames, 201u);
  EXPECT_EQ(status[2].counters.drops, 0u);

  const SimTiming timing = source.timing();
  EXPECT_EQ(timing.frames_not_ready, 6u);
  EXPECT_EQ(timing.frames_not_rendered, 2u);  // 15 and 16
  EXPECT_EQ(timing.frames_rendered, 19u);     // 14 rendered, too late
  EXPECT_EQ(timing.imu_late, 0u);
  EXPECT_EQ(timing.paced, 201u + 15u);
  // The renderer never started the frames it skipped.
  const std::vector<size_t> started = frames->started();
  EXPECT_EQ(std::count(started.begin(), started.end(), 15u), 0);
  EXPECT_EQ(std::count(started.begin(), started.end(), 16u), 0);

  // cam0 went degraded at each run of drops and back to streaming at the next frame.
  int degraded = 0;
  for (const auto& [name, health] : sink.health_changes()) {
    if (name == "cam0" && health == StreamHealth::kDegraded) ++degraded;
  }
  EXPECT_EQ(degraded, 3);
}

TEST(SimSourceTest, PacedRunSleepsToAbsoluteDeadlinesAtTheRate) {
  auto owned = std::make_unique<FakeFrames>(/*stereo=*/false, /*duration_s=*/0.5);
  FakeFrames* frames = owned.get();
  SimSourceOptions options;
  options.rate = 4.0;
  options.predict_render_time = false;
  FakeReplayClock clock(1000);
  core::Expected<std::unique_ptr<SimSource>> created_source =
      SimSource::Create(std::move(owned), options, &clock);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  SimSource& source = **created_source;
  CollectingSink sink;
  SyncWithRenderer(&source, frames, &sink, {});
  const std::vector<Delivered> items = RunToEnd(source, sink);
  ASSERT_EQ(items.size(), 101u + 11u);
  for (const Delivered& d : items) {
    const core::TimeNs t_ns =
        d.is_frame ? frames->frame_times()[d.sequence]
                   : frames->imu()[static_cast<size_t>(std::llround(d.accel_mps2.x()))].t_ns;
    EXPECT_EQ(d.t_ns, 1000 + (t_ns - kT0Ns) / 4);
    EXPECT_EQ(source.SessionTimeNs(d.t_ns), t_ns);
  }
  // Every sleep aims at a deadline or a slice of the way there, never past the last item.
  const std::vector<core::TimeNs>& targets = clock.sleep_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_TRUE(std::is_sorted(targets.begin(), targets.end()));
  EXPECT_EQ(targets.back(), 1000 + core::SecondsToNs(0.5) / 4);
  EXPECT_EQ(source.timing().late, 0u);
}

TEST(SimSourceTest, StopInTheMiddleReturnsAndDeliversNoMore) {
  SimSourceOptions options;
  options.rate = 1.0;  // real time, on the host clock: 10 s of session
  core::Expected<std::unique_ptr<SimSource>> created_source =
      SimSource::Create(std::make_unique<FakeFrames>(/*stereo=*/true, /*duration_s=*/10.0), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  SimSource& source = **created_source;
  CollectingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  while (sink.size() < 20) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  source.Stop();
  const size_t after_stop = sink.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_EQ(sink.size(), after_stop);
  EXPECT_LT(after_stop, 2001u + 2u * 201u);
  EXPECT_FALSE(source.finished());
  for (const StreamStatus& s : source.Status()) EXPECT_EQ(s.health, StreamHealth::kStopped);
  EXPECT_FALSE(source.Start(&sink).ok());  // a session plays once
  source.Stop();                           // idempotent
}

TEST(SimSourceOptionsTest, InvalidOptionsAreRejectedWithTheField) {
  SimSourceOptions options;
  options.rate = -1.0;
  EXPECT_NE(options.Validate().message().find("rate must be >= 0"), std::string::npos);
  options = {};
  options.render_ahead_frames = 0;
  EXPECT_NE(options.Validate().message().find("render_ahead_frames must be >= 1, got 0"),
            std::string::npos);
  const core::Expected<std::unique_ptr<SimSource>> source =
      SimSource::Create(std::make_unique<FakeFrames>(/*stereo=*/true, /*duration_s=*/1.0), options);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("render_ahead_frames must be >= 1, got 0"),
            std::string::npos);
  CitySimOptions city;
  city.dataset.sessions = 2;
  city.session = 2;
  EXPECT_EQ(city.Validate().message(), "sim: session must be in [0, sessions = 2), got 2");
}

// --- The real simulator and the source config ------------------------------------------------

using SimConfigTest = longmap::testing::TempDirTest;

TEST_F(SimConfigTest, LiveSimSessionEqualsWhatSimCityWritesPixelForPixelAndBitForBit) {
  // Session 1 of 2 (appearance change 0.7, shared route), 0.3 s, stereo, in a city with coarse
  // textures (they take most of the time to build; the code path is the same).
  CitySimOptions options;
  longmap::sim::CityDatasetOptions& dataset = options.dataset;
  dataset.sessions = 2;
  dataset.seed = 5;
  dataset.duration_s = 0.3;
  dataset.stereo = true;
  dataset.appearance_change = 0.7;
  dataset.route = longmap::sim::RouteMode::kShared;
  dataset.render.num_threads = 2;
  dataset.city.num_threads = 2;
  dataset.city.facade_texel_m = 0.06;
  dataset.city.ground_texel_m = 0.06;
  options.session = 1;
  ASSERT_TRUE(longmap::sim::GenerateCityDataset((dir_ / "city").string(), dataset, false).ok());
  const core::Expected<io::AslDataset> written =
      io::AslDataset::Open((dir_ / "city" / "session_01").string());
  ASSERT_TRUE(written.ok()) << written.status().ToString();

  core::Expected<std::unique_ptr<CitySimFrames>> frames = CitySimFrames::Create(options);
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  EXPECT_EQ((*frames)->Describe(), "sim city seed 5, session 1 of 2, 0.3 s, stereo");
  SimSourceOptions source_options;
  source_options.rate = 0.0;
  source_options.restamp_to_host = false;
  core::Expected<std::unique_ptr<SimSource>> created_source =
      SimSource::Create(std::move(*frames), source_options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  SimSource& source = **created_source;
  CollectingSink sink;
  const std::vector<Delivered> items = RunToEnd(source, sink);

  // IMU: every sample, bit for bit (the csv holds shortest round-trip decimals).
  const std::vector<sensors::ImuSample>& imu = written->imu();
  std::vector<Delivered> got_imu;
  std::vector<std::vector<Delivered>> got_frames(2);
  for (const Delivered& d : items) {
    if (d.is_frame) {
      got_frames[static_cast<size_t>(d.camera)].push_back(d);
    } else {
      got_imu.push_back(d);
    }
  }
  ASSERT_EQ(got_imu.size(), imu.size());
  for (size_t i = 0; i < imu.size(); ++i) {
    ASSERT_EQ(got_imu[i].t_ns, imu[i].t_ns) << i;
    ASSERT_EQ(got_imu[i].accel_mps2, imu[i].accel_mps2) << i;
    ASSERT_EQ(got_imu[i].gyro_radps, imu[i].gyro_radps) << i;
  }
  // Frames: every PNG decoded and compared pixel for pixel.
  for (size_t c = 0; c < 2; ++c) {
    const std::vector<io::AslFrame>& expected = written->frames(c);
    ASSERT_EQ(expected.size(), 7u);
    ASSERT_EQ(got_frames[c].size(), expected.size()) << "cam" << c;
    for (size_t k = 0; k < expected.size(); ++k) {
      const Delivered& d = got_frames[c][k];
      EXPECT_EQ(d.t_ns, expected[k].t_ns);
      EXPECT_EQ(d.sequence, k);
      const core::Expected<cv::Mat> png = written->LoadImage(c, k);
      ASSERT_TRUE(png.ok()) << png.status().ToString();
      ASSERT_EQ(d.width, png->cols);
      ASSERT_EQ(d.height, png->rows);
      size_t differing = 0;
      for (int y = 0; y < png->rows; ++y) {
        for (int x = 0; x < png->cols; ++x) {
          differing += d.pixels[static_cast<size_t>(y * png->cols + x)] != png->at<uint8_t>(y, x);
        }
      }
      EXPECT_EQ(differing, 0u) << "cam" << c << " frame " << k;
    }
  }
  // Ground truth is the session's, for scoring.
  ASSERT_TRUE(written->ground_truth().has_value());
  EXPECT_EQ(source.frames().ground_truth().poses.size(), written->ground_truth()->poses.size());
}

TEST_F(SimConfigTest, SimConfigParsesEveryKeyAndUsesTheDefaultsOtherwise) {
  const std::string path = Write("all.yaml",
                                 "source: sim\nreplay:\n  rate: 0.5\n  prefetch_frames: 3\n"
                                 "sim:\n  seed: 9\n  sessions: 3\n  session: 2\n"
                                 "  duration_s: 4\n  stereo: false\n  route: shared\n"
                                 "  appearance_change: 1\n  threads: 1\n");
  const core::Expected<SourceConfig> c = ReadSourceConfig(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->type, SourceType::kSim);
  EXPECT_STREQ(SourceTypeName(c->type), "sim");
  EXPECT_EQ(c->replay.rate, 0.5);
  EXPECT_EQ(c->replay.prefetch_frames, 3);
  EXPECT_EQ(c->sim.dataset.seed, 9u);
  EXPECT_EQ(c->sim.dataset.sessions, 3);
  EXPECT_EQ(c->sim.session, 2);
  EXPECT_EQ(c->sim.dataset.duration_s, 4.0);
  EXPECT_FALSE(c->sim.dataset.stereo);
  EXPECT_EQ(c->sim.dataset.route, longmap::sim::RouteMode::kShared);
  EXPECT_EQ(c->sim.dataset.appearance_change, 1.0);
  EXPECT_EQ(c->sim.dataset.render.num_threads, 1);
  EXPECT_EQ(c->sim.dataset.city.num_threads, 1);
  // (OpenSource on a sim config is run end to end by tests/integration/record_replay_cli_test.)

  const core::Expected<SourceConfig> d =
      ReadSourceConfig(Write("defaults.yaml", "source: sim\n"));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->replay.rate, 1.0);
  EXPECT_EQ(d->sim.dataset.seed, 1u);
  EXPECT_EQ(d->sim.dataset.sessions, 4);
  EXPECT_EQ(d->sim.session, 0);
  EXPECT_EQ(d->sim.dataset.duration_s, 60.0);
  EXPECT_TRUE(d->sim.dataset.stereo);
}

TEST_F(SimConfigTest, BadSimKeysFailNamingTheFileAndTheKey) {
  const std::string unknown =
      Write("unknown.yaml", "source: sim\nsim:\n  seed: 1\n  colour: red\n");
  const core::Status s1 = ReadSourceConfig(unknown).status();
  EXPECT_NE(s1.message().find(unknown), std::string::npos) << s1.ToString();
  EXPECT_NE(s1.message().find("sim.colour"), std::string::npos) << s1.ToString();

  const std::string route = Write("route.yaml", "source: sim\nsim:\n  route: sideways\n");
  const core::Status s2 = ReadSourceConfig(route).status();
  EXPECT_NE(s2.message().find(route), std::string::npos) << s2.ToString();
  EXPECT_NE(s2.message().find("sim.route' must be own or shared, got 'sideways'"),
            std::string::npos)
      << s2.ToString();

  const std::string session =
      Write("session.yaml", "source: sim\nsim:\n  sessions: 2\n  session: 5\n");
  const core::Status s3 = ReadSourceConfig(session).status();
  EXPECT_NE(s3.message().find(session), std::string::npos) << s3.ToString();
  EXPECT_NE(s3.message().find("session must be in [0, sessions = 2), got 5"), std::string::npos)
      << s3.ToString();

  const std::string typed = Write("typed.yaml", "source: sim\nsim:\n  duration_s: long\n");
  const core::Status s4 = ReadSourceConfig(typed).status();
  EXPECT_NE(s4.message().find("sim.duration_s' must be a number, got 'long'"), std::string::npos)
      << s4.ToString();

  // A live-only block is not a sim key.
  const std::string live = Write("live.yaml", "source: sim\nlive:\n  calibration: x.yaml\n");
  const core::Status s5 = ReadSourceConfig(live).status();
  EXPECT_NE(s5.message().find("live"), std::string::npos) << s5.ToString();
}

TEST_F(SimConfigTest, ShippedExampleConfigParses) {
  const core::Expected<SourceConfig> c =
      ReadSourceConfig(std::string(LONGMAP_SOURCE_DIR) + "/config/sources/sim.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->type, SourceType::kSim);
  EXPECT_TRUE(c->sim.Validate().ok());
}

}  // namespace
}  // namespace longmap::drivers::sim
