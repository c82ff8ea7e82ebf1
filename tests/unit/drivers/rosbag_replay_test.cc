// ROS1 bags written here with librosbag-storage replay exactly like the same data as an ASL
// folder (mono8, and mono16 of either byte order against 16-bit PNGs), with header stamps, not
// bag times; a missing topic, a topic of the wrong type and a file that is no bag are errors
// naming the bag and the topic.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "drivers/replay/asl_replay_data.h"
#include "drivers/replay/replay_source.h"
#include "drivers/replay/rosbag_replay_data.h"
#include "tests/unit/drivers/replay_test_data.h"
#include "tests/unit/drivers/rosbag_fixture.h"

namespace longmap::drivers::replay {
namespace {

using testing::BagImageSpec;
using testing::BagImuSpec;
using testing::CollectingSink;
using testing::Delivered;

constexpr core::TimeNs kRecorderLatencyNs = 3'000'000;  // bag time = header stamp + 3 ms

class RosbagReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_rosbag_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The session as bag messages; 16-bit images as mono16, cam1's big-endian. IMU messages are
  // written in reverse so the reader must sort them by header stamp.
  std::string WriteBag(const testing::TestSession& session, const std::string& name) {
    std::vector<BagImageSpec> images;
    for (const auto& frames : session.frames) {
      for (const testing::TestFrame& f : frames) {
        BagImageSpec spec;
        spec.topic = "/cam" + std::to_string(f.camera) + "/image_raw";
        spec.header_ns = f.t_ns;
        spec.bag_ns = f.t_ns + kRecorderLatencyNs;
        spec.width = static_cast<uint32_t>(f.image.cols);
        spec.height = static_cast<uint32_t>(f.image.rows);
        const bool wide = f.image.depth() == CV_16U;
        spec.encoding = wide ? "mono16" : "mono8";
        spec.is_bigendian = wide && f.camera == 1;
        spec.step = spec.width * (wide ? 2 : 1) + 4;  // padded rows
        spec.data.assign(static_cast<size_t>(spec.step) * spec.height, 0xAB);
        for (int y = 0; y < f.image.rows; ++y) {
          for (int x = 0; x < f.image.cols; ++x) {
            uint8_t* p = spec.data.data() + static_cast<size_t>(y) * spec.step;
            if (!wide) {
              p[x] = f.image.at<uint8_t>(y, x);
            } else {
              const uint16_t v = f.image.at<uint16_t>(y, x);
              p[2 * x + (spec.is_bigendian ? 0 : 1)] = static_cast<uint8_t>(v >> 8);
              p[2 * x + (spec.is_bigendian ? 1 : 0)] = static_cast<uint8_t>(v & 0xff);
            }
          }
        }
        images.push_back(std::move(spec));
      }
    }
    std::vector<BagImuSpec> imu;
    for (auto it = session.imu.rbegin(); it != session.imu.rend(); ++it) {
      BagImuSpec spec;
      spec.header_ns = it->t_ns;
      spec.bag_ns = it->t_ns + kRecorderLatencyNs;
      spec.accel = {it->accel_mps2.x(), it->accel_mps2.y(), it->accel_mps2.z()};
      spec.gyro = {it->gyro_radps.x(), it->gyro_radps.y(), it->gyro_radps.z()};
      imu.push_back(spec);
    }
    const std::string path = (dir_ / name).string();
    const std::string error = testing::WriteTestBag(path, images, imu);
    EXPECT_EQ(error, "");
    return path;
  }

  static std::vector<Delivered> Replay(std::unique_ptr<ReplayData> data) {
    ReplayOptions options;
    options.rate = 0.0;
    options.restamp_to_host = false;
    core::Expected<std::unique_ptr<ReplaySource>> created_source =
        ReplaySource::Create(std::move(data), options);
    EXPECT_TRUE(created_source.ok()) << created_source.status().ToString();
    if (!created_source.ok()) return {};
    ReplaySource& source = **created_source;
    CollectingSink sink;
    EXPECT_TRUE(source.Start(&sink).ok());
    EXPECT_TRUE(source.WaitUntilFinished(30 * core::kNsPerSecond));
    source.Stop();
    for (const StreamStatus& s : source.Status()) {
      EXPECT_EQ(s.counters.drops, 0u) << s.name << ": " << s.last_error;
    }
    return sink.items();
  }

  void ExpectBagReplaysLikeAsl(bool sixteen_bit) {
    const testing::TestSession session = testing::MakeSession(1'403'636'579'763'555'580, sixteen_bit);
    const std::string asl = (dir_ / "asl").string();
    ASSERT_TRUE(testing::WriteAslSession(asl, session).ok());
    const std::string bag = WriteBag(session, "session.bag");
    auto asl_data = AslReplayData::Open(asl);
    ASSERT_TRUE(asl_data.ok()) << asl_data.status().ToString();
    auto bag_data = RosbagReplayData::Open(bag, RosbagTopics{}, session.rig);
    ASSERT_TRUE(bag_data.ok()) << bag_data.status().ToString();
    EXPECT_EQ((*bag_data)->counters().imu_messages, 100u);
    EXPECT_EQ((*bag_data)->counters().imu_out_of_order, 0u);
    const std::vector<Delivered> from_asl = Replay(std::move(asl_data).value());
    const std::vector<Delivered> from_bag = Replay(std::move(bag_data).value());
    const std::vector<Delivered> want = testing::ExpectedStream(session);
    ASSERT_EQ(from_asl.size(), want.size());
    ASSERT_EQ(from_bag.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(from_asl[i], want[i]) << "ASL item " << i;
      ASSERT_EQ(from_bag[i], from_asl[i]) << "bag item " << i;
    }
  }

  std::filesystem::path dir_;
};

TEST_F(RosbagReplayTest, Mono8BagReplaysIdenticallyToTheSameDataAsAnAslFolder) {
  ExpectBagReplaysLikeAsl(/*sixteen_bit=*/false);
}

TEST_F(RosbagReplayTest, Mono16BagOfEitherByteOrderReplaysLike16BitPngs) {
  ExpectBagReplaysLikeAsl(/*sixteen_bit=*/true);
}

TEST_F(RosbagReplayTest, MissingTopicIsAnErrorNamingTheBagAndTheTopic) {
  const testing::TestSession session = testing::MakeSession();
  const std::string bag = WriteBag(session, "session.bag");
  RosbagTopics topics;
  topics.image_topics = {"/cam0/image_raw", "/cam2/image_raw"};
  const auto data = RosbagReplayData::Open(bag, topics, session.rig);
  ASSERT_FALSE(data.ok());
  EXPECT_EQ(data.status().code(), core::StatusCode::kNotFound);
  EXPECT_EQ(data.status().message(),
            bag + ": topic '/cam2/image_raw' is not in the bag (topics: /cam0/image_raw "
                  "[sensor_msgs/Image], /cam1/image_raw [sensor_msgs/Image], /imu0 "
                  "[sensor_msgs/Imu])");
  topics = RosbagTopics{};
  topics.imu_topic = "/imu1";
  EXPECT_NE(RosbagReplayData::Open(bag, topics, session.rig).status().message().find(
                "topic '/imu1' is not in the bag"),
            std::string::npos);
}

TEST_F(RosbagReplayTest, TopicOfTheWrongTypeIsAnError) {
  const testing::TestSession session = testing::MakeSession();
  BagImageSpec image;
  image.topic = "/imu0";
  image.header_ns = image.bag_ns = 1000;  // bag time 0 is below ros::TIME_MIN
  image.width = 1;
  image.height = 1;
  image.step = 1;
  image.data = {7};
  const std::string bag = (dir_ / "typed.bag").string();
  ASSERT_EQ(testing::WriteTestBag(bag, {image}, {}), "");
  RosbagTopics topics;
  topics.image_topics = {"/imu0"};
  topics.imu_topic = "/imu";
  sensors::Rig mono = session.rig;
  mono.cameras.pop_back();
  EXPECT_EQ(RosbagReplayData::Open(bag, topics, mono).status().message(),
            bag + ": topic '/imu' is not in the bag (topics: /imu0 [sensor_msgs/Image])");
  topics.image_topics = {"/cam0/image_raw"};
  topics.imu_topic = "/imu0";
  const auto data = RosbagReplayData::Open(bag, topics, mono);
  EXPECT_EQ(data.status().message(), bag + ": topic '/cam0/image_raw' is not in the bag (topics: "
                                           "/imu0 [sensor_msgs/Image])");
  // Same bag, the image topic asked for as the IMU.
  BagImageSpec cam = image;
  cam.topic = "/cam0/image_raw";
  ASSERT_EQ(testing::WriteTestBag(bag, {image, cam}, {}), "");
  EXPECT_EQ(RosbagReplayData::Open(bag, topics, mono).status().message(),
            bag + ": topic '/imu0' has type sensor_msgs/Image, expected sensor_msgs/Imu");
}

TEST_F(RosbagReplayTest, FileThatIsNoBagIsAnErrorNamingIt) {
  const testing::TestSession session = testing::MakeSession();
  const std::string text = (dir_ / "notes.bag").string();
  std::ofstream(text) << "this is not a bag\n";
  const auto data = RosbagReplayData::Open(text, RosbagTopics{}, session.rig);
  ASSERT_FALSE(data.ok());
  EXPECT_EQ(data.status().code(), core::StatusCode::kIoError);
  EXPECT_EQ(data.status().message().rfind(text + ": cannot read the ROS1 bag: ", 0), 0u)
      << data.status().message();
  const std::string missing = (dir_ / "missing.bag").string();
  EXPECT_EQ(RosbagReplayData::Open(missing, RosbagTopics{}, session.rig)
                .status()
                .message()
                .rfind(missing + ": cannot read the ROS1 bag: ", 0),
            0u);
}

TEST_F(RosbagReplayTest, CalibrationMustHaveOneCameraPerImageTopic) {
  const testing::TestSession session = testing::MakeSession();
  const std::string bag = WriteBag(session, "session.bag");
  RosbagTopics topics;
  topics.image_topics = {"/cam0/image_raw"};
  EXPECT_EQ(RosbagReplayData::Open(bag, topics, session.rig).status().message(),
            bag + ": the calibration has 2 cameras but 1 image topics are given (camera i is "
                  "image topic i)");
  topics.image_topics = {"/cam0/image_raw", "/cam0/image_raw"};
  EXPECT_EQ(RosbagReplayData::Open(bag, topics, session.rig).status().message(),
            bag + ": image topic '/cam0/image_raw' is given twice");
}

TEST_F(RosbagReplayTest, UnsupportedEncodingSkipsTheFrameWithAnErrorNamingIt) {
  testing::TestSession session = testing::MakeSession();
  session.rig.cameras.pop_back();
  BagImageSpec rgb;
  rgb.topic = "/cam0/image_raw";
  rgb.header_ns = 1000;
  rgb.bag_ns = 1000;
  rgb.width = 1;
  rgb.height = 1;
  rgb.encoding = "rgb8";
  rgb.step = 3;
  rgb.data = {1, 2, 3};
  BagImageSpec mono = rgb;
  mono.header_ns = mono.bag_ns = 2000;
  mono.encoding = "mono8";
  mono.step = 1;
  mono.data = {9};
  BagImuSpec imu;
  imu.header_ns = imu.bag_ns = 1500;
  const std::string bag = (dir_ / "rgb.bag").string();
  ASSERT_EQ(testing::WriteTestBag(bag, {rgb, mono}, {imu}), "");
  RosbagTopics topics;
  topics.image_topics = {"/cam0/image_raw"};
  auto data = RosbagReplayData::Open(bag, topics, session.rig);
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  ReplayOptions options;
  options.rate = 0.0;
  options.restamp_to_host = false;
  core::Expected<std::unique_ptr<ReplaySource>> created_source =
      ReplaySource::Create(std::move(data).value(), options);
  ASSERT_TRUE(created_source.ok()) << created_source.status().ToString();
  ReplaySource& source = **created_source;
  CollectingSink sink;
  ASSERT_TRUE(source.Start(&sink).ok());
  ASSERT_TRUE(source.WaitUntilFinished(10 * core::kNsPerSecond));
  source.Stop();
  const std::vector<Delivered> got = sink.items();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_FALSE(got[0].is_frame);
  EXPECT_EQ(got[0].t_ns, 1500);
  EXPECT_TRUE(got[1].is_frame);
  EXPECT_EQ(got[1].t_ns, 2000);
  EXPECT_EQ(got[1].pixels, std::vector<uint8_t>{9});
  EXPECT_EQ(got[1].sequence, 1u);
  const StreamStatus cam0 = source.Status()[0];
  EXPECT_EQ(cam0.counters.drops, 1u);
  EXPECT_EQ(cam0.counters.errors, 1u);
  EXPECT_EQ(cam0.last_error, "unsupported: " + bag +
                                 ": topic '/cam0/image_raw' message 0: image encoding 'rgb8' is "
                                 "not supported (mono8, mono16)");
}

}  // namespace
}  // namespace longmap::drivers::replay
