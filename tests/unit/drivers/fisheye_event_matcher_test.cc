#include "drivers/usb_imu/fisheye_event_matcher.h"

#include <gtest/gtest.h>

#include <random>

namespace longmap::drivers::usb_imu {
namespace {

TimestampEvent FisheyeEvent(uint64_t frame, core::TimeNs t_ns) {
  TimestampEvent e;
  e.source = TimestampEvent::Source::kFisheyeCamera;
  e.frame_number = frame;
  e.t_ns = t_ns;
  return e;
}

TEST(FisheyeCounterTest, ReadsBothFirmwareLayouts) {
  CameraFrame f;
  f.width = 16;
  f.height = 1;
  f.stride = 16;
  f.pixels.assign(16, 0x80);
  // FW >= 1.27.2.90: counter 0b1011 in the LSBs of pixels 0..3, exposure 0b00000101 in 4..11.
  f.pixels[0] |= 1;
  f.pixels[1] |= 1;
  f.pixels[3] |= 1;
  f.pixels[4] |= 1;
  f.pixels[6] |= 1;
  EXPECT_EQ(ReadFisheyeCounter(f, FisheyeCounterLayout::kLsbOfPixels0To3), 0b1011);
  EXPECT_EQ(ReadFisheyeExposureUs(f), 5 * 200);
  f.pixels[0] = 0x3c;
  EXPECT_EQ(ReadFisheyeCounter(f, FisheyeCounterLayout::kLowNibblePixel0), 0xc);
}

// 30 Hz frames; V4L2 stamps each 6-9 ms after its MOTION_CAM event. A burst of 20 frames is lost
// (beyond the 15 the legacy library's 4-bit reconstruction survives); every frame still gets its
// own event, never one 16 frames off.
TEST(FisheyeEventMatcherTest, MatchesAcrossLongDropsWithoutAliasing) {
  core::Expected<FisheyeEventMatcher> created = FisheyeEventMatcher::Create();
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  FisheyeEventMatcher& matcher = *created;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<core::TimeNs> latency(6'000'000, 9'000'000);
  constexpr core::TimeNs kPeriod = 33'333'333;
  int checked = 0;
  for (uint64_t n = 0; n < 300; ++n) {
    const core::TimeNs event_t = 1'000'000'000 + static_cast<core::TimeNs>(n) * kPeriod;
    matcher.AddEvent(FisheyeEvent(4090 + n, event_t));  // the 12-bit number wraps early on
    if (n >= 100 && n < 120) continue;                  // frames lost on the video side
    const uint8_t counter4 = static_cast<uint8_t>((4090 + n) & 0xf);
    const auto matched = matcher.Match(counter4, event_t + latency(rng));
    ASSERT_TRUE(matched.has_value()) << n;
    ASSERT_EQ(*matched, event_t) << n;
    ++checked;
  }
  EXPECT_EQ(checked, 280);
  EXPECT_EQ(matcher.matched(), 280u);
  EXPECT_EQ(matcher.unmatched(), 0u);
  ASSERT_TRUE(matcher.latency_ns().has_value());
  EXPECT_NEAR(*matcher.latency_ns(), 7.5e6, 1.0e6);
  // A frame with no event in the window is refused, not matched to a neighbour.
  EXPECT_FALSE(matcher.Match(0x3, 1'000'000'000 + 400 * kPeriod).has_value());
  EXPECT_EQ(matcher.unmatched(), 1u);
}

}  // namespace
}  // namespace longmap::drivers::usb_imu
