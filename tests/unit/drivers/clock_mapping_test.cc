#include "drivers/clock_mapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace longmap::drivers {
namespace {

TEST(WrapUnwrapperTest, AddsExactlyTwoToTheNPerWrap) {
  WrapUnwrapper u(32);
  // True 64-bit counter stepping 40e6 ticks (1.25 s at 32 MHz) across five wraps.
  const int64_t start = (int64_t{1} << 32) - 100'000'000;
  int64_t first = -1;
  for (int64_t truth = start; truth < start + 5 * (int64_t{1} << 32); truth += 40'000'000) {
    const int64_t unwrapped = u.Unwrap(static_cast<uint64_t>(truth) & 0xffffffffu);
    if (first < 0) first = unwrapped;
    // Not one tick of drift, however many wraps (the legacy library lost 1 per wrap).
    ASSERT_EQ(unwrapped - first, truth - start);
  }
}

TEST(WrapUnwrapperTest, TwelveBitCounterToleratesSmallReordering) {
  WrapUnwrapper u(12);
  EXPECT_EQ(u.Unwrap(4094), 4094);
  EXPECT_EQ(u.Unwrap(4095), 4095);
  EXPECT_EQ(u.Unwrap(1), 4097);     // wrapped, 4096 lost
  EXPECT_EQ(u.Unwrap(0), 4096);     // late arrival: back by one, not forward by 4095
  EXPECT_EQ(u.Unwrap(2048), 2048);  // exactly half the range away: taken as earlier
  u.Reset();
  u.Seed(3 * 4096 + 10);  // a late source joins the device's epoch
  EXPECT_EQ(u.Unwrap(4090), 2 * 4096 + 4090);
}

struct JitterModel {
  // One-sided, heavy-tailed USB delivery delay: mostly sub-millisecond, a quarter of the
  // transfers 1-5 ms late, a few percent Pareto-distributed up to 50 ms.
  std::mt19937_64 rng{20240601};
  int64_t Sample() {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double p = u(rng);
    double delay_ms;
    if (p < 0.70) {
      delay_ms = -0.3 * std::log(1.0 - u(rng));
    } else if (p < 0.95) {
      delay_ms = 1.0 + 4.0 * u(rng);
    } else {
      delay_ms = std::min(50.0, 5.0 / std::pow(1.0 - u(rng), 1.0 / 1.2));
    }
    return static_cast<int64_t>(delay_ms * 1e6);
  }
};

// A ZR300-like stream: a transfer every 4-5 ms for 11 minutes, 32 MHz ticks that wrap five times,
// a device clock 50 ppm fast, one-sided jitter of several ms. The mapped time of every sample
// must stay within 0.1 ms of the truth once the fit has a second of data, and the error at the
// end (after five wraps) must be no worse than at the start.
TEST(ClockMapperTest, SubTenthMillisecondUnderHeavyTailedJitterSkewAndWraps) {
  constexpr double kSkew = 50e-6;
  const int64_t host0_ns = 5'000'000'000'000;                    // host uptime at device tick 0
  const int64_t start_ticks = (int64_t{1} << 32) - 320'000'000;  // first wrap after 10 s
  core::Expected<ClockMapper> created = ClockMapper::Create();
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ClockMapper& mapper = *created;
  WrapUnwrapper unwrap(32);
  JitterModel jitter;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> period_ticks(128'000, 160'000);  // 4-5 ms

  int64_t ticks = start_ticks;
  int64_t unwrapped0 = -1;
  double max_error_after_warmup_ns = 0.0;
  double max_error_last_minute_ns = 0.0;
  double max_naive_error_ns = 0.0;
  double sum_abs_error_ns = 0.0;
  int64_t counted = 0;
  const int64_t total_ticks = 5 * (int64_t{1} << 32) + 320'000'000;
  while (ticks < start_ticks + total_ticks) {
    ticks += period_ticks(rng);
    const int64_t unwrapped = unwrap.Unwrap(static_cast<uint64_t>(ticks) & 0xffffffffu);
    if (unwrapped0 < 0) unwrapped0 = unwrapped - (ticks - start_ticks);
    ASSERT_EQ(unwrapped - unwrapped0, ticks - start_ticks);
    const int64_t device_ns = unwrapped * 125 / 4;
    const double elapsed_ns = static_cast<double>(ticks - start_ticks) * 31.25;
    const int64_t truth_ns =
        host0_ns + static_cast<int64_t>(std::llround(elapsed_ns * (1.0 + kSkew)));
    const int64_t arrival_ns = truth_ns + jitter.Sample();
    mapper.AddObservation(device_ns, arrival_ns);
    const double error_ns = std::abs(static_cast<double>(mapper.ToHost(device_ns) - truth_ns));
    max_naive_error_ns = std::max(max_naive_error_ns, static_cast<double>(arrival_ns - truth_ns));
    if (elapsed_ns > 1e9) {
      max_error_after_warmup_ns = std::max(max_error_after_warmup_ns, error_ns);
      sum_abs_error_ns += error_ns;
      ++counted;
    }
    if (elapsed_ns > static_cast<double>(total_ticks) * 31.25 - 60e9) {
      max_error_last_minute_ns = std::max(max_error_last_minute_ns, error_ns);
    }
  }
  std::printf(
      "{\"clock_mapper\": {\"observations\": %lld, \"max_error_us\": %.2f, "
      "\"mean_error_us\": %.2f, \"max_error_last_minute_us\": %.2f, "
      "\"max_arrival_delay_ms\": %.2f, \"skew_ppm\": %.3f, \"resets\": %llu}}\n",
      static_cast<long long>(counted), max_error_after_warmup_ns / 1e3,
      sum_abs_error_ns / counted / 1e3, max_error_last_minute_ns / 1e3, max_naive_error_ns / 1e6,
      mapper.skew() * 1e6, static_cast<unsigned long long>(mapper.resets()));
  EXPECT_GT(max_naive_error_ns, 20e6);  // the jitter really is several ms and more
  EXPECT_LT(max_error_after_warmup_ns, 0.1e6);
  EXPECT_LT(max_error_last_minute_ns, 0.1e6);
  EXPECT_NEAR(mapper.skew(), kSkew, 5e-6);
  EXPECT_EQ(mapper.resets(), 0u);
  EXPECT_LE(mapper.window_size(), 2813u);  // at most 11.25 s of transfers >= 4 ms apart
}

TEST(ClockMapperTest, RestartsWhenTheDeviceClockJumps) {
  core::Expected<ClockMapper> created = ClockMapper::Create();
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ClockMapper& mapper = *created;
  const int64_t offset_ns = 1'000'000'000;
  for (int64_t t = 0; t < 2'000'000'000; t += 5'000'000) mapper.AddObservation(t, t + offset_ns);
  EXPECT_EQ(mapper.ToHost(1'000'000'000), 1'000'000'000 + offset_ns);
  // The module power-cycled: its clock restarts at 0 while the host goes on.
  EXPECT_TRUE(mapper.AddObservation(1'000, 2'000'000'000 + offset_ns + 7'000'000));
  EXPECT_EQ(mapper.resets(), 1u);
  EXPECT_EQ(mapper.window_size(), 1u);
  EXPECT_EQ(mapper.ToHost(1'000), 2'000'000'000 + offset_ns + 7'000'000);
  // A device time far behind the fit (arrival before mapped time) also restarts it.
  mapper.Reset();
  mapper.AddObservation(0, 100'000'000);
  EXPECT_TRUE(mapper.AddObservation(5'000'000, 50'000'000));
  EXPECT_EQ(mapper.resets(), 2u);
}

TEST(ClockMapperTest, RepeatedDeviceTimeKeepsTheEarlierArrival) {
  core::Expected<ClockMapper> created = ClockMapper::Create();
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ClockMapper& mapper = *created;
  mapper.AddObservation(1000, 5000);
  EXPECT_FALSE(mapper.AddObservation(1000, 7000));
  EXPECT_EQ(mapper.ToHost(1000), 5000);
  mapper.AddObservation(1000, 4500);
  EXPECT_EQ(mapper.ToHost(1000), 4500);
  EXPECT_EQ(mapper.window_size(), 1u);
}

TEST(ClockMapperTest, OptionsValidation) {
  ClockMapperOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.min_skew_span_ns = o.window_ns;
  EXPECT_EQ(o.Validate().message(),
            "ClockMapperOptions.min_skew_span_ns: expected in [0, window_ns), got 10000000000");
  EXPECT_EQ(ClockMapper::Create(o).status().message(),
            "ClockMapperOptions.min_skew_span_ns: expected in [0, window_ns), got 10000000000");
}

}  // namespace
}  // namespace longmap::drivers
