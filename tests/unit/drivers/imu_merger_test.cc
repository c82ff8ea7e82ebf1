#include "drivers/imu_merger.h"

#include <gtest/gtest.h>

#include <vector>

namespace longmap::drivers {
namespace {

ImuMeasurement Accel(core::TimeNs t, const Eigen::Vector3d& a) {
  ImuMeasurement m;
  m.t_ns = t;
  m.has_accel = true;
  m.accel_mps2 = a;
  return m;
}
ImuMeasurement Gyro(core::TimeNs t, const Eigen::Vector3d& g) {
  ImuMeasurement m;
  m.t_ns = t;
  m.has_gyro = true;
  m.gyro_radps = g;
  return m;
}
// Linear in time, so linear interpolation must reproduce it exactly.
Eigen::Vector3d AccelAt(core::TimeNs t) {
  const double s = static_cast<double>(t) * 1e-9;
  return Eigen::Vector3d(1.0 + 2.0 * s, -9.81 + 0.5 * s, 0.25 - 3.0 * s);
}

// ZR300 rates: accel 250 Hz (4 ms), gyro 200 Hz (5 ms), phases unrelated, delivered in bursts
// with gyro sometimes ahead of accel.
TEST(ImuMergerTest, InterpolatesAccelAtGyroTimesExactly) {
  core::Expected<ImuMerger> created = ImuMerger::Create();
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ImuMerger& merger = *created;
  std::vector<sensors::ImuSample> out;
  std::vector<ImuMeasurement> input;
  for (core::TimeNs t = 1'300'000; t < 1'000'000'000; t += 4'000'000)
    input.push_back(Accel(t, AccelAt(t)));
  for (core::TimeNs t = 0; t < 1'000'000'000; t += 5'000'000) {
    input.push_back(Gyro(t, Eigen::Vector3d(t * 1e-9, 0.1, -0.2)));
  }
  // Deliver in 20 ms bursts, gyro before accel within a burst.
  std::stable_sort(input.begin(), input.end(),
                   [](const ImuMeasurement& a, const ImuMeasurement& b) {
                     const auto burst = [](const ImuMeasurement& m) { return m.t_ns / 20'000'000; };
                     if (burst(a) != burst(b)) return burst(a) < burst(b);
                     return a.has_gyro && !b.has_gyro;
                   });
  for (const ImuMeasurement& m : input) merger.Add(m, &out);

  // Gyro at 0 precedes the first accel (1.3 ms): dropped, never extrapolated.
  EXPECT_EQ(merger.counters().dropped_before_accel, 1u);
  // The last gyro sample (995 ms) is bracketed by accel at 993.3 and 997.3 ms.
  EXPECT_EQ(merger.pending_gyro(), 0u);
  ASSERT_EQ(out.size(), 199u);
  for (size_t i = 0; i < out.size(); ++i) {
    const core::TimeNs t = static_cast<core::TimeNs>(i + 1) * 5'000'000;
    EXPECT_EQ(out[i].t_ns, t);
    EXPECT_NEAR((out[i].accel_mps2 - AccelAt(t)).norm(), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(out[i].gyro_radps.x(), t * 1e-9);
  }
}

TEST(ImuMergerTest, GapsOrderAndPassThrough) {
  ImuMergerOptions options;
  options.max_accel_gap_ns = 20'000'000;
  core::Expected<ImuMerger> created = ImuMerger::Create(options);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ImuMerger& merger = *created;
  std::vector<sensors::ImuSample> out;
  merger.Add(Accel(0, AccelAt(0)), &out);
  merger.Add(Accel(50'000'000, AccelAt(50'000'000)), &out);  // 50 ms hole
  merger.Add(Gyro(25'000'000, Eigen::Vector3d::Ones()), &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(merger.counters().dropped_accel_gap, 1u);
  merger.Add(Accel(40'000'000, AccelAt(40'000'000)), &out);  // backwards
  EXPECT_EQ(merger.counters().dropped_out_of_order, 1u);
  merger.Add(Accel(54'000'000, AccelAt(54'000'000)), &out);
  merger.Add(Gyro(52'000'000, Eigen::Vector3d::Ones()), &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR((out[0].accel_mps2 - AccelAt(52'000'000)).norm(), 0.0, 1e-12);

  ImuMeasurement both = Accel(60'000'000, Eigen::Vector3d(1, 2, 3));
  both.has_gyro = true;
  both.gyro_radps = Eigen::Vector3d(4, 5, 6);
  merger.Add(both, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].gyro_radps, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(merger.counters().passed_through, 1u);
  EXPECT_EQ(merger.counters().emitted, 2u);

  ImuMergerOptions bad;
  bad.max_pending_gyro = 0;
  EXPECT_EQ(bad.Validate().message(), "ImuMergerOptions.max_pending_gyro: expected >= 1, got 0");
  EXPECT_EQ(ImuMerger::Create(bad).status().message(),
            "ImuMergerOptions.max_pending_gyro: expected >= 1, got 0");
}

TEST(ImuMergerTest, StalledAccelBoundsMemory) {
  ImuMergerOptions options;
  options.max_pending_gyro = 8;
  core::Expected<ImuMerger> created = ImuMerger::Create(options);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ImuMerger& merger = *created;
  std::vector<sensors::ImuSample> out;
  merger.Add(Accel(0, AccelAt(0)), &out);
  for (int i = 1; i <= 20; ++i) merger.Add(Gyro(i * 5'000'000, Eigen::Vector3d::Zero()), &out);
  EXPECT_EQ(merger.pending_gyro(), 8u);
  EXPECT_EQ(merger.counters().dropped_overflow, 12u);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace longmap::drivers
