#include "shared/io/asl_dataset_writer.h"

#include <unistd.h>

#include <random>

#include <gtest/gtest.h>

#include "shared/io/asl_dataset.h"
#include "tests/testing/pose_matchers.h"
#include "tests/unit/io/io_test_util.h"

namespace longmap::io {
namespace {

using testing::TempFolder;

constexpr core::TimeNs kStartNs = 1403636579758555392;
constexpr core::TimeNs kFramePeriodNs = 50'000'000;  // 20 Hz
constexpr core::TimeNs kImuPeriodNs = 5'000'000;     // 200 Hz

// Deterministic content: what a simulator would stream in.
struct Recording {
  std::vector<std::vector<cv::Mat>> images;  // per camera, per frame
  std::vector<sensors::ImuSample> imu;
  Trajectory ground_truth;
};

Recording MakeRecording(size_t num_cameras, size_t num_frames) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> pixel(0, 255);
  std::normal_distribution<double> noise(0.0, 1.0);
  Recording r;
  r.images.resize(num_cameras);
  for (size_t c = 0; c < num_cameras; ++c) {
    for (size_t f = 0; f < num_frames; ++f) {
      cv::Mat image(48, 64, CV_8UC1);
      for (int v = 0; v < image.rows; ++v) {
        for (int u = 0; u < image.cols; ++u) image.at<uint8_t>(v, u) = static_cast<uint8_t>(pixel(rng));
      }
      r.images[c].push_back(image);
    }
  }
  const size_t num_imu = num_frames * (kFramePeriodNs / kImuPeriodNs);
  r.ground_truth.source_format = TrajectoryFormat::kEuroc;
  for (size_t i = 0; i < num_imu; ++i) {
    sensors::ImuSample s;
    s.t_ns = kStartNs + static_cast<core::TimeNs>(i) * kImuPeriodNs;
    s.gyro_radps = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) * 0.1;
    s.accel_mps2 = Eigen::Vector3d(noise(rng), noise(rng), 9.81 + noise(rng));
    r.imu.push_back(s);
    StampedPose pose;
    pose.t_ns = s.t_ns;
    core::Vector6d xi;
    xi << noise(rng), noise(rng), noise(rng), noise(rng), noise(rng), noise(rng);
    pose.T_W_B = core::SE3::Exp(xi);
    pose.v_W = Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    pose.gyro_bias = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) * 1e-3;
    pose.accel_bias = Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) * 1e-2;
    r.ground_truth.poses.push_back(pose);
  }
  return r;
}

core::Status WriteRecording(const std::string& root, const sensors::Rig& rig,
                            const Recording& r) {
  LONGMAP_ASSIGN_OR_RETURN(AslDatasetWriter writer, AslDatasetWriter::Create(root, rig));
  size_t next_imu = 0;
  for (size_t f = 0; f < r.images[0].size(); ++f) {
    const core::TimeNs t_ns = kStartNs + static_cast<core::TimeNs>(f) * kFramePeriodNs;
    while (next_imu < r.imu.size() && r.imu[next_imu].t_ns <= t_ns) {
      LONGMAP_RETURN_IF_ERROR(writer.AddImu(r.imu[next_imu++]));
    }
    for (size_t c = 0; c < r.images.size(); ++c) {
      LONGMAP_RETURN_IF_ERROR(writer.AddImage(c, t_ns, r.images[c][f]));
    }
  }
  while (next_imu < r.imu.size()) LONGMAP_RETURN_IF_ERROR(writer.AddImu(r.imu[next_imu++]));
  LONGMAP_RETURN_IF_ERROR(writer.SetGroundTruth(r.ground_truth));
  return writer.Finish();
}

bool Exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

TEST(AslDatasetWriterTest, WriteThenReadGivesTheSameData) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(2);
  const Recording recording = MakeRecording(2, 5);
  const std::string root = dir.Join("sim/session0");
  ASSERT_TRUE(WriteRecording(root, rig, recording).ok());
  EXPECT_FALSE(Exists(root + ".tmp-" + std::to_string(::getpid())));

  core::Expected<AslDataset> dataset = AslDataset::Open(root);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  testing::ExpectCamerasAndExtrinsicsEqual(rig, dataset->rig());
  testing::ExpectImuNoiseEqual(rig.imu, dataset->rig().imu);
  EXPECT_EQ(dataset->rig().time_offset_ns, rig.time_offset_ns);
  EXPECT_TRUE(dataset->stereo_synchronized());
  for (size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(dataset->frames(c).size(), 5u);
    for (size_t f = 0; f < 5; ++f) {
      EXPECT_EQ(dataset->frames(c)[f].t_ns, kStartNs + static_cast<core::TimeNs>(f) * kFramePeriodNs);
      core::Expected<cv::Mat> image = dataset->LoadImage(c, f);
      ASSERT_TRUE(image.ok()) << image.status().ToString();
      EXPECT_EQ(cv::norm(*image, recording.images[c][f], cv::NORM_INF), 0.0);
    }
  }
  // Shortest round-trip text: IMU samples come back bit-exact.
  ASSERT_EQ(dataset->imu().size(), recording.imu.size());
  for (size_t i = 0; i < recording.imu.size(); ++i) {
    EXPECT_EQ(dataset->imu()[i].t_ns, recording.imu[i].t_ns);
    EXPECT_EQ(dataset->imu()[i].gyro_radps, recording.imu[i].gyro_radps);
    EXPECT_EQ(dataset->imu()[i].accel_mps2, recording.imu[i].accel_mps2);
  }
  // Ground truth goes through trajectory.h's EuRoC writer, which prints a fixed precision.
  ASSERT_TRUE(dataset->ground_truth().has_value());
  ASSERT_EQ(dataset->ground_truth()->poses.size(), recording.ground_truth.poses.size());
  for (size_t i = 0; i < recording.ground_truth.poses.size(); ++i) {
    const StampedPose& read = dataset->ground_truth()->poses[i];
    EXPECT_EQ(read.t_ns, recording.ground_truth.poses[i].t_ns);
    EXPECT_TRUE(longmap::testing::PosesNear(read.T_W_B, recording.ground_truth.poses[i].T_W_B,
                                            /*max_translation_m=*/1e-6,
                                            /*max_rotation_rad=*/1e-6));
  }
}

TEST(AslDatasetWriterTest, SameInputGivesByteIdenticalFiles) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(2);
  const Recording recording = MakeRecording(2, 3);
  ASSERT_TRUE(WriteRecording(dir.Join("a"), rig, recording).ok());
  ASSERT_TRUE(WriteRecording(dir.Join("b"), rig, recording).ok());
  const auto a = testing::ReadTree(dir.Join("a"));
  const auto b = testing::ReadTree(dir.Join("b"));
  // 2 x (data.csv, sensor.yaml, 3 images) + imu0 (data.csv, sensor.yaml) + ground truth.
  EXPECT_EQ(a.size(), 13u);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.at("mav0/cam0/data.csv").rfind(
                "#timestamp [ns],filename\n1403636579758555392,1403636579758555392.png\n", 0),
            0u);
}

TEST(AslDatasetWriterTest, AbandonedWriterLeavesNothingAndKeepsTheOldDataset) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(1);
  const std::string root = dir.Join("session");
  ASSERT_TRUE(WriteRecording(root, rig, MakeRecording(1, 2)).ok());
  const auto before = testing::ReadTree(root);
  {
    core::Expected<AslDatasetWriter> writer = AslDatasetWriter::Create(root, rig);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    ASSERT_TRUE(writer->AddImage(0, 5, cv::Mat(48, 64, CV_8UC1, cv::Scalar(7))).ok());
    ASSERT_TRUE(writer->AddImu(sensors::ImuSample{}).ok());
    EXPECT_TRUE(Exists(writer->temp_root() + "/mav0/cam0/data/5.png"));
  }  // destroyed without Finish()
  EXPECT_FALSE(Exists(root + ".tmp-" + std::to_string(::getpid())));
  EXPECT_TRUE(testing::ReadTree(root) == before);

  const std::string fresh = dir.Join("fresh");
  {
    core::Expected<AslDatasetWriter> writer = AslDatasetWriter::Create(fresh, rig);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  }
  EXPECT_FALSE(Exists(fresh));
  EXPECT_FALSE(Exists(fresh + ".tmp-" + std::to_string(::getpid())));
}

TEST(AslDatasetWriterTest, FinishReplacesAnExistingDataset) {
  TempFolder dir;
  const std::string root = dir.Join("session");
  ASSERT_TRUE(WriteRecording(root, testing::MakeTestRig(2), MakeRecording(2, 3)).ok());
  ASSERT_TRUE(WriteRecording(root, testing::MakeTestRig(1), MakeRecording(1, 2)).ok());
  core::Expected<AslDataset> dataset = AslDataset::Open(root);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_EQ(dataset->num_cameras(), 1u);
  EXPECT_EQ(dataset->frames(0).size(), 2u);
  EXPECT_FALSE(Exists(root + "/mav0/cam1"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);  // no temporary or old folder left beside it
}

TEST(AslDatasetWriterTest, RefusesToReplaceSomethingElse) {
  TempFolder dir;
  testing::WriteText(dir.Join("home/notes.txt"), "precious");
  core::Expected<AslDatasetWriter> writer =
      AslDatasetWriter::Create(dir.Join("home"), testing::MakeTestRig(1));
  ASSERT_FALSE(writer.ok());
  EXPECT_EQ(writer.status().message(),
            dir.Join("home") + ": exists and is not an ASL dataset (no mav0/ inside); refusing "
                               "to replace it");
  EXPECT_EQ(testing::ReadText(dir.Join("home/notes.txt")), "precious");
}

TEST(AslDatasetWriterTest, RejectsBadInput) {
  TempFolder dir;
  core::Expected<AslDatasetWriter> writer =
      AslDatasetWriter::Create(dir.Join("out/"), testing::MakeTestRig(1));
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  const std::string root = dir.Join("out");
  EXPECT_EQ(writer->root(), root);
  const cv::Mat image(48, 64, CV_8UC1, cv::Scalar(1));
  ASSERT_TRUE(writer->AddImage(0, 100, image).ok());
  EXPECT_EQ(writer->AddImage(0, 100, image).message(),
            root + ": cam0 image at t = 100 ns: timestamp does not increase (previous 100 ns)");
  EXPECT_EQ(writer->AddImage(0, 200, cv::Mat(480, 640, CV_8UC1)).message(),
            root + ": cam0 image at t = 200 ns: size 640x480 differs from the calibrated 64x48");
  EXPECT_EQ(writer->AddImage(0, 200, cv::Mat(48, 64, CV_32FC1)).message(),
            root + ": cam0 image at t = 200 ns: must be 8- or 16-bit with 1, 3 or 4 channels");
  EXPECT_EQ(writer->AddImage(1, 200, image).message(),
            root + ": camera index 1 out of range (the rig has 1 cameras)");
  sensors::ImuSample sample;
  sample.t_ns = 10;
  ASSERT_TRUE(writer->AddImu(sample).ok());
  EXPECT_EQ(writer->AddImu(sample).message(),
            root + ": IMU sample at t = 10 ns: timestamp does not increase (previous 10 ns)");
  EXPECT_EQ(writer->num_images(), 1u);
  EXPECT_EQ(writer->num_imu_samples(), 1u);
  ASSERT_TRUE(writer->Finish().ok());
  EXPECT_EQ(writer->Finish().message(), root + ": Finish() called twice");
  core::Expected<AslDataset> dataset = AslDataset::Open(root);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_EQ(dataset->frames(0).size(), 1u);
  EXPECT_FALSE(dataset->ground_truth().has_value());
}

}  // namespace
}  // namespace longmap::io
