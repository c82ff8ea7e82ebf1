// DatasetRecorder: what a source delivers ends up in an ASL folder that reads back exactly;
// separate accel and gyro are merged at the gyro times; data the format cannot take is dropped
// and counted; the duration window; nothing appears at the root without Finish.

#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "drivers/replay/dataset_recorder.h"
#include "shared/io/asl_dataset.h"
#include "tests/unit/drivers/replay_test_data.h"

namespace longmap::drivers::replay {
namespace {

class DatasetRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_recorder_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    session_ = testing::MakeSession(1'000'000'000);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  CameraFrame Frame(const testing::TestFrame& f) const {
    CameraFrame frame;
    frame.camera_index = f.camera;
    frame.t_ns = f.t_ns;
    frame.sequence = f.index;
    frame.width = f.image.cols;
    frame.height = f.image.rows;
    frame.stride = f.image.cols + 3;  // padded rows must be written unpadded
    frame.pixels.assign(static_cast<size_t>(frame.stride) * frame.height, 0);
    for (int y = 0; y < frame.height; ++y) {
      for (int x = 0; x < frame.width; ++x) {
        frame.pixels[static_cast<size_t>(y) * frame.stride + x] = f.image.at<uint8_t>(y, x);
      }
    }
    return frame;
  }

  std::filesystem::path dir_;
  testing::TestSession session_;
};

TEST_F(DatasetRecorderTest, RecordsFramesAndMergedImuThatReadBackExactly) {
  const std::string root = (dir_ / "out").string();
  RecorderOptions options;
  options.when_full = QueueFullPolicy::kBlock;
  auto recorder = DatasetRecorder::Create(root, session_.rig, options);
  ASSERT_TRUE(recorder.ok()) << recorder.status().ToString();
  // The ZR300 way: accel and gyro separately, accel offset by 1 ms. The merger puts the accel,
  // linear in time here, at the gyro times exactly.
  for (const sensors::ImuSample& s : session_.imu) {
    ImuMeasurement accel;
    accel.t_ns = s.t_ns - 1'000'000;
    accel.has_accel = true;
    accel.accel_mps2 = Eigen::Vector3d(1e-9 * static_cast<double>(accel.t_ns), 2.0, 3.0);
    (*recorder)->OnImu(accel);
    ImuMeasurement gyro;
    gyro.t_ns = s.t_ns;
    gyro.has_gyro = true;
    gyro.gyro_radps = s.gyro_radps;
    (*recorder)->OnImu(gyro);
  }
  for (const auto& frames : session_.frames) {
    for (const testing::TestFrame& f : frames) (*recorder)->OnCameraFrame(Frame(f));
  }
  EXPECT_FALSE(std::filesystem::exists(root));  // not before Finish
  ASSERT_TRUE((*recorder)->Finish().ok());
  const RecorderStats stats = (*recorder)->stats();
  EXPECT_EQ(stats.images, (std::vector<uint64_t>{10, 10}));
  // The last gyro sample waits for an accel sample after it, which never comes.
  EXPECT_EQ(stats.imu_samples, session_.imu.size() - 1);
  EXPECT_EQ(stats.total_drops(), 0u);

  const core::Expected<io::AslDataset> dataset = io::AslDataset::Open(root);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ASSERT_EQ(dataset->imu().size(), session_.imu.size() - 1);
  for (size_t i = 0; i < dataset->imu().size(); ++i) {
    const sensors::ImuSample& got = dataset->imu()[i];
    EXPECT_EQ(got.t_ns, session_.imu[i].t_ns);
    EXPECT_NEAR(got.accel_mps2.x(), 1e-9 * static_cast<double>(got.t_ns), 1e-9);
    EXPECT_NEAR((got.gyro_radps - session_.imu[i].gyro_radps).norm(), 0.0, 1e-12);
  }
  for (size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(dataset->frames(c).size(), 10u);
    for (size_t k = 0; k < 10; ++k) {
      EXPECT_EQ(dataset->frames(c)[k].t_ns, session_.frames[c][k].t_ns);
      const core::Expected<cv::Mat> image = dataset->LoadImage(c, k);
      ASSERT_TRUE(image.ok());
      EXPECT_EQ(cv::norm(*image, session_.frames[c][k].image, cv::NORM_INF), 0.0);
    }
  }
  EXPECT_EQ(dataset->rig().cameras.size(), 2u);
}

TEST_F(DatasetRecorderTest, DataTheFormatCannotTakeIsDroppedAndCounted) {
  const std::string root = (dir_ / "out").string();
  auto recorder = DatasetRecorder::Create(root, session_.rig, RecorderOptions{});
  ASSERT_TRUE(recorder.ok());
  DatasetRecorder& r = **recorder;
  r.OnCameraFrame(Frame(session_.frames[0][1]));
  r.OnCameraFrame(Frame(session_.frames[0][0]));  // earlier than the previous: out of order
  r.OnCameraFrame(Frame(session_.frames[0][1]));  // the same time again
  CameraFrame wrong_size = Frame(session_.frames[1][0]);
  wrong_size.width = 16;
  r.OnCameraFrame(std::move(wrong_size));
  CameraFrame unknown = Frame(session_.frames[1][0]);
  unknown.camera_index = 2;
  r.OnCameraFrame(std::move(unknown));
  ImuMeasurement both;
  both.has_accel = both.has_gyro = true;
  both.t_ns = 2'000'000'000;
  r.OnImu(both);
  both.t_ns = 1'999'000'000;
  r.OnImu(both);  // the merger passes it through; the recorder refuses the step back
  ASSERT_TRUE(r.Finish().ok());
  const RecorderStats stats = r.stats();
  EXPECT_EQ(stats.images, (std::vector<uint64_t>{1, 0}));
  EXPECT_EQ(stats.imu_samples, 1u);
  EXPECT_EQ(stats.dropped_bad_frame, 2u);
  EXPECT_EQ(stats.dropped_out_of_order + stats.imu_merger.dropped_out_of_order, 3u);
  EXPECT_EQ(stats.total_drops(), 5u);
}

TEST_F(DatasetRecorderTest, DurationWindowCutsTheRecordingAtFirstStampPlusDuration) {
  RecorderOptions options;
  options.duration_ns = 200'000'000;  // 0.2 s from the first datum
  auto recorder = DatasetRecorder::Create((dir_ / "out").string(), session_.rig, options);
  ASSERT_TRUE(recorder.ok());
  for (const sensors::ImuSample& s : session_.imu) {
    ImuMeasurement m;
    m.t_ns = s.t_ns;
    m.has_accel = m.has_gyro = true;
    (*recorder)->OnImu(m);
  }
  EXPECT_TRUE((*recorder)->duration_reached());
  ASSERT_TRUE((*recorder)->Finish().ok());
  // Samples every 5 ms from t0: t0 .. t0 + 200 ms inclusive.
  EXPECT_EQ((*recorder)->stats().imu_samples, 41u);
  EXPECT_EQ((*recorder)->stats().after_duration, 59u);
  EXPECT_EQ((*recorder)->stats().last_t_ns - (*recorder)->stats().first_t_ns, 200'000'000);
}

TEST_F(DatasetRecorderTest, WithoutFinishNothingAppears) {
  const std::string root = (dir_ / "out").string();
  {
    auto recorder = DatasetRecorder::Create(root, session_.rig, RecorderOptions{});
    ASSERT_TRUE(recorder.ok());
    (*recorder)->OnCameraFrame(Frame(session_.frames[0][0]));
  }
  EXPECT_FALSE(std::filesystem::exists(root));
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    ADD_FAILURE() << "left behind: " << entry.path();
  }
}

}  // namespace
}  // namespace longmap::drivers::replay
