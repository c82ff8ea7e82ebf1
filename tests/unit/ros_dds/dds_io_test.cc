#include "ros_dds/dds_io.h"

#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

#include "tests/testing/pose_matchers.h"

namespace longmap::dds {
namespace {

// Loopback only (config/cyclonedds.xml), and a domain of its own so that a concurrently running
// daemon test never crosses this one.
constexpr int kDomain = 17;

class DdsIoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setenv("CYCLONEDDS_URI",
           ("file://" + std::string(LONGMAP_SOURCE_DIR) + "/config/cyclonedds.xml").c_str(), 1);
  }
  void SetUp() override {
    auto p = Participant::Create(kDomain);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    participant_ = std::move(p).value();
  }
  // Waits for discovery (a few ms on loopback), bounded.
  static bool Matched(const Writer& w, const Reader& r) {
    for (int i = 0; i < 500; ++i) {
      if (w.MatchedReaders() > 0 && r.MatchedWriters() > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  std::unique_ptr<Participant> participant_;
};

TEST(DdsStampTest, SplitAndJoinAreExactInverses) {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  SplitStamp(1234567890123456789LL, &sec, &nanosec);
  EXPECT_EQ(sec, 1234567890);
  EXPECT_EQ(nanosec, 123456789u);
  EXPECT_EQ(JoinStamp(sec, nanosec), 1234567890123456789LL);
}

TEST(DdsTypeTest, TypeNamesFollowRos2) {
  EXPECT_STREQ(TopicTypeName(TopicType::kPoseStamped), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_STREQ(TopicTypeName(TopicType::kOdometry), "nav_msgs::msg::dds_::Odometry_");
}

TEST_F(DdsIoTest, PoseStampedRoundTrip) {
  auto writer = Writer::Create(participant_.get(), TopicType::kPoseStamped, "rt/test/pose", 10);
  auto reader = Reader::Create(participant_.get(), TopicType::kPoseStamped, "rt/test/pose", 10);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_TRUE(Matched(**writer, **reader));
  PoseStampedData sent;
  sent.stamp_ns = 42 * core::kNsPerSecond + 7;
  sent.frame_id = "map";
  sent.pose = core::SE3::Exp((core::Vector6d() << 1.0, -2.0, 3.0, 0.1, 0.2, -0.3).finished());
  ASSERT_TRUE((*writer)->Write(sent).ok());
  auto taken = (*reader)->Take(core::SecondsToNs(2.0));
  ASSERT_TRUE(taken.ok()) << taken.status().ToString();
  ASSERT_TRUE(taken->has_value());
  const ReceivedSample& got = **taken;
  EXPECT_EQ(got.pose.stamp_ns, sent.stamp_ns);
  EXPECT_EQ(got.pose.frame_id, "map");
  EXPECT_TRUE(testing::PosesNear(got.pose.pose, sent.pose, 1e-12, 1e-12));
  // Nothing more: a timeout, not an error.
  auto none = (*reader)->Take(core::MillisecondsToNs(20));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST_F(DdsIoTest, OdometryAndStatusRoundTrip) {
  auto odom_w = Writer::Create(participant_.get(), TopicType::kOdometry, "rt/test/odom", 10);
  auto odom_r = Reader::Create(participant_.get(), TopicType::kOdometry, "rt/test/odom", 10);
  auto status_w = Writer::Create(participant_.get(), TopicType::kStatus, "rt/test/status", 10);
  auto status_r = Reader::Create(participant_.get(), TopicType::kStatus, "rt/test/status", 10);
  ASSERT_TRUE(odom_w.ok() && odom_r.ok() && status_w.ok() && status_r.ok());
  ASSERT_TRUE(Matched(**odom_w, **odom_r));
  ASSERT_TRUE(Matched(**status_w, **status_r));

  OdometryData odom;
  odom.stamp_ns = 5 * core::kNsPerSecond;
  odom.frame_id = "odom";
  odom.child_frame_id = "base_link";
  odom.pose = core::SE3(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), Eigen::Vector3d(1, 2, 3));
  odom.pose_covariance(0, 0) = 0.01;
  odom.pose_covariance(5, 4) = -0.002;
  odom.linear_mps = {1.5, 0.0, -0.1};
  ASSERT_TRUE((*odom_w)->Write(odom).ok());
  auto got_odom = (*odom_r)->Take(core::SecondsToNs(2.0));
  ASSERT_TRUE(got_odom.ok() && got_odom->has_value());
  const OdometryData& o = (*got_odom)->odometry;
  EXPECT_EQ(o.child_frame_id, "base_link");
  EXPECT_EQ(o.pose_covariance(5, 4), -0.002);
  EXPECT_EQ(o.linear_mps, odom.linear_mps);
  EXPECT_TRUE(testing::PosesNear(o.pose, odom.pose, 1e-12, 1e-12));

  StatusData status;
  status.stamp_ns = 9;
  status.localization_state = 1;
  status.localization_state_name = "localized";
  status.frames_in = 100;
  status.frames_dropped = 2;
  status.latency_p99_ms = 12.5;
  ASSERT_TRUE((*status_w)->Write(status).ok());
  auto got_status = (*status_r)->Take(core::SecondsToNs(2.0));
  ASSERT_TRUE(got_status.ok() && got_status->has_value());
  const StatusData& s = (*got_status)->status;
  EXPECT_EQ(s.localization_state_name, "localized");
  EXPECT_EQ(s.frames_in, 100u);
  EXPECT_EQ(s.frames_dropped, 2u);
  EXPECT_EQ(s.latency_p99_ms, 12.5);
}

}  // namespace
}  // namespace longmap::dds
