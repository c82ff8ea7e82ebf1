#include "drivers/frame_synchronizer.h"

#include <gtest/gtest.h>

#include <vector>

namespace longmap::drivers {
namespace {

CameraFrame Frame(int camera, core::TimeNs t, uint64_t seq) {
  CameraFrame f;
  f.camera_index = camera;
  f.t_ns = t;
  f.sequence = seq;
  return f;
}

TEST(FrameSynchronizerTest, PairsStereoWithinToleranceAndAppliesTimeOffset) {
  FrameSynchronizerOptions options;
  options.time_offset_ns = -1'500'000;  // Kalibr: t_imu = t_cam + offset
  core::Expected<FrameSynchronizer> created = FrameSynchronizer::Create(options);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  FrameSynchronizer& sync = *created;
  std::vector<FrameBundle> out;
  constexpr core::TimeNs kPeriod = 50'000'000;  // 20 Hz
  for (uint64_t i = 0; i < 10; ++i) {
    const core::TimeNs t = 1'000'000'000 + static_cast<core::TimeNs>(i) * kPeriod;
    const core::TimeNs skew = (i % 2 ? 1 : -1) * 700'000;  // within the 2 ms tolerance
    if (i == 4) {
      sync.Add(Frame(0, t, i), &out);  // cam1 lost this one
      continue;
    }
    // cam1 sometimes arrives first.
    if (i % 3 == 0) {
      sync.Add(Frame(1, t + skew, i), &out);
      sync.Add(Frame(0, t, i), &out);
    } else {
      sync.Add(Frame(0, t, i), &out);
      sync.Add(Frame(1, t + skew, i), &out);
    }
  }
  ASSERT_EQ(out.size(), 9u);
  EXPECT_EQ(sync.counters().unmatched, 1u);
  for (const FrameBundle& b : out) {
    ASSERT_EQ(b.frames.size(), 2u);
    EXPECT_EQ(b.frames[0].sequence, b.frames[1].sequence);
    EXPECT_EQ(b.frames[0].camera_index, 0);
    EXPECT_EQ(b.frames[1].camera_index, 1);
    EXPECT_EQ(b.t_ns, 1'000'000'000 + static_cast<core::TimeNs>(b.frames[0].sequence) * kPeriod -
                          1'500'000);
    EXPECT_EQ(b.t_ns, b.frames[0].t_ns);
  }
  EXPECT_EQ(out[4].frames[0].sequence, 5u);
}

TEST(FrameSynchronizerTest, RejectsBadInputAndBoundsADeadCamera) {
  FrameSynchronizerOptions options;
  options.max_buffered_per_camera = 3;
  core::Expected<FrameSynchronizer> created = FrameSynchronizer::Create(options);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  FrameSynchronizer& sync = *created;
  std::vector<FrameBundle> out;
  sync.Add(Frame(2, 0, 0), &out);
  EXPECT_EQ(sync.counters().bad_camera, 1u);
  for (uint64_t i = 0; i < 10; ++i) sync.Add(Frame(0, 1000 + i * 50'000'000, i), &out);
  EXPECT_EQ(sync.counters().unmatched, 7u);  // cam1 never came: only the last 3 are kept
  sync.Add(Frame(0, 5, 99), &out);
  EXPECT_EQ(sync.counters().out_of_order, 1u);
  EXPECT_TRUE(out.empty());

  FrameSynchronizerOptions mono;
  mono.num_cameras = 1;
  core::Expected<FrameSynchronizer> single = FrameSynchronizer::Create(mono);
  ASSERT_TRUE(single.ok()) << single.status().ToString();
  single->Add(Frame(0, 42, 0), &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t_ns, 42);
}

TEST(FrameSynchronizerTest, CreateRejectsBadOptionsNamingTheField) {
  FrameSynchronizerOptions none;
  none.num_cameras = 0;
  const core::Expected<FrameSynchronizer> a = FrameSynchronizer::Create(none);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(), "FrameSynchronizerOptions.num_cameras: expected >= 1, got 0");
  FrameSynchronizerOptions negative;
  negative.tolerance_ns = -1;
  const core::Expected<FrameSynchronizer> b = FrameSynchronizer::Create(negative);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().message(), "FrameSynchronizerOptions.tolerance_ns: expected >= 0, got -1");
}

}  // namespace
}  // namespace longmap::drivers
