#include "shared/io/asl_dataset.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "shared/io/euroc_calibration.h"
#include "tests/unit/io/io_test_util.h"

namespace longmap::io {
namespace {

using testing::TempFolder;
using testing::WriteText;

constexpr const char* kImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
// The first lines of EuRoC MH_01_easy imu0/data.csv (CRLF as in the dataset).
constexpr const char* kImuLines =
    "1403636579758555392,-0.099134701513277898,0.14730578886832138,0.02722713633111154,"
    "8.1476917083333333,-0.37592158333333331,-2.4026292499999999\r\n"
    "1403636579763555584,-0.099134701513277898,0.14032447186034408,0.029321531433504733,"
    "8.033280791666666,-0.40861041666666664,-2.4026292499999999\r\n";
constexpr const char* kGroundTruth =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]\n"
    "1403636580838555648,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,-0.082152,"
    "-0.027876,0.033207,0.800006,-0.003172,0.021267,0.078502,-0.025266,0.136696,0.075593\n";

// A two-camera ASL folder made by hand (not by our writer), with 64x48 images.
class AslDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.Join("MH_01_easy");
    mav0_ = root_ + "/mav0";
    ASSERT_TRUE(WriteEurocRig(mav0_, testing::MakeTestRig(2)).ok());
    WriteCamera(0, {1000, 2000, 3000});
    WriteCamera(1, {1000, 2000, 3000});
    WriteText(mav0_ + "/imu0/data.csv", std::string(kImuHeader) + kImuLines);
  }

  void WriteCamera(int index, const std::vector<int64_t>& stamps) {
    const std::string cam = mav0_ + "/cam" + std::to_string(index);
    std::string csv = "#timestamp [ns],filename\n";
    std::filesystem::create_directories(cam + "/data");
    for (const int64_t t : stamps) {
      csv += std::to_string(t) + "," + std::to_string(t) + ".png\n";
      cv::Mat image(48, 64, CV_8UC1, cv::Scalar(static_cast<double>((t / 1000 + index) % 256)));
      cv::imwrite(cam + "/data/" + std::to_string(t) + ".png", image);
    }
    WriteText(cam + "/data.csv", csv);
  }

  core::Status OpenError() {
    core::Expected<AslDataset> dataset = AslDataset::Open(root_);
    return dataset.ok() ? core::Status::Ok() : dataset.status();
  }

  TempFolder dir_;
  std::string root_;
  std::string mav0_;
};

TEST_F(AslDatasetTest, ParsesFramesImuAndRig) {
  core::Expected<AslDataset> dataset = AslDataset::Open(root_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ASSERT_EQ(dataset->num_cameras(), 2u);
  EXPECT_EQ(dataset->rig().cameras[1].label, "cam1");
  ASSERT_EQ(dataset->frames(0).size(), 3u);
  EXPECT_EQ(dataset->frames(0)[2].t_ns, 3000);
  EXPECT_EQ(dataset->frames(0)[2].filename, "3000.png");
  EXPECT_EQ(dataset->ImagePath(1, 0), mav0_ + "/cam1/data/1000.png");
  ASSERT_EQ(dataset->imu().size(), 2u);
  const sensors::ImuSample& s = dataset->imu()[1];
  EXPECT_EQ(s.t_ns, 1403636579763555584);
  EXPECT_EQ(s.gyro_radps, Eigen::Vector3d(-0.099134701513277898, 0.14032447186034408,
                                          0.029321531433504733));
  EXPECT_EQ(s.accel_mps2, Eigen::Vector3d(8.033280791666666, -0.40861041666666664,
                                          -2.4026292499999999));
  EXPECT_FALSE(dataset->ground_truth().has_value());
  EXPECT_TRUE(dataset->stereo_synchronized());
}

TEST_F(AslDatasetTest, AcceptsMav0AsRootAndReadsGroundTruth) {
  WriteText(mav0_ + "/state_groundtruth_estimate0/data.csv", kGroundTruth);
  core::Expected<AslDataset> dataset = AslDataset::Open(mav0_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_EQ(dataset->mav0_dir(), mav0_);
  ASSERT_TRUE(dataset->ground_truth().has_value());
  ASSERT_EQ(dataset->ground_truth()->poses.size(), 1u);
  const StampedPose& pose = dataset->ground_truth()->poses[0];
  EXPECT_EQ(pose.t_ns, 1403636580838555648);
  EXPECT_EQ(pose.T_W_B.t(), Eigen::Vector3d(4.688319, -1.786938, 0.783338));
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.534108, -0.153029, -0.827383, -0.082152)
                                   .normalized();
  EXPECT_NEAR(pose.T_W_B.q().angularDistance(q), 0.0, 1e-12);
}

TEST_F(AslDatasetTest, LoadsImagesAsEightBitGrey) {
  core::Expected<AslDataset> dataset = AslDataset::Open(root_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  core::Expected<cv::Mat> image = dataset->LoadImage(1, 1);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(image->at<uint8_t>(10, 10), 3);  // t / 1000 + camera index

  // 16 bit keeps the high byte: 0x1234 -> 0x12.
  cv::imwrite(mav0_ + "/cam0/data/1000.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(0x1234)));
  image = dataset->LoadImage(0, 0);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(image->at<uint8_t>(0, 0), 0x12);

  // Colour: luma 0.299 R + 0.587 G + 0.114 B = 0.299 * 90 + 0.587 * 60 + 0.114 * 30 = 65.55.
  cv::imwrite(mav0_ + "/cam0/data/2000.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(30, 60, 90)));
  image = dataset->LoadImage(0, 1);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(image->at<uint8_t>(47, 63), 66);
}

TEST_F(AslDatasetTest, MissingOrBrokenImagesAreNamed) {
  core::Expected<AslDataset> dataset = AslDataset::Open(root_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  std::filesystem::remove(mav0_ + "/cam1/data/2000.png");
  core::Expected<cv::Mat> image = dataset->LoadImage(1, 1);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().code(), core::StatusCode::kNotFound);
  EXPECT_EQ(image.status().message(),
            mav0_ + "/cam1/data/2000.png: image file is missing (cam1 frame 1, t = 2000 ns)");

  WriteText(mav0_ + "/cam1/data/3000.png", "not a png");
  image = dataset->LoadImage(1, 2);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().code(), core::StatusCode::kCorrupt);
  EXPECT_EQ(image.status().message(),
            mav0_ + "/cam1/data/3000.png: cannot decode the image (cam1 frame 2, t = 3000 ns)");
}

TEST_F(AslDatasetTest, PairsStereoFrames) {
  WriteCamera(1, {1000, 3000, 4000});
  core::Expected<AslDataset> dataset = AslDataset::Open(root_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_FALSE(dataset->stereo_synchronized());
  const StereoPairing pairing = dataset->PairFrames();
  using Pair = std::pair<size_t, size_t>;
  EXPECT_EQ(pairing.pairs, (std::vector<Pair>{{0, 0}, {2, 1}}));
  EXPECT_EQ(pairing.unpaired_first, 1u);   // 2000
  EXPECT_EQ(pairing.unpaired_second, 1u);  // 4000
  EXPECT_FALSE(pairing.all_paired());

  WriteCamera(1, {1100, 2100, 3100});
  dataset = AslDataset::Open(root_);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_EQ(dataset->PairFrames(0, 1, 99).pairs.size(), 0u);
  EXPECT_TRUE(dataset->PairFrames(0, 1, 100).all_paired());
}

TEST_F(AslDatasetTest, RejectsAShortCsvLine) {
  const std::string path = mav0_ + "/imu0/data.csv";
  WriteText(path, std::string(kImuHeader) + kImuLines + "1403636579768555520,0.1,0.2,0.3,1,2\n");
  EXPECT_EQ(OpenError().message(), path + ":4: expected 7 comma-separated fields, got 6");
}

TEST_F(AslDatasetTest, RejectsABadNumber) {
  const std::string path = mav0_ + "/imu0/data.csv";
  WriteText(path, std::string(kImuHeader) + kImuLines + "1403636579768555520,0.1,0.2,0.3,1,2,x\n");
  EXPECT_EQ(OpenError().message(),
            path + ":4: field 7 'a_RS_S_z': expected a finite number, got 'x'");
  WriteText(path, std::string(kImuHeader) + "14036365797685555.20,0.1,0.2,0.3,1,2,3\n");
  EXPECT_EQ(OpenError().message(),
            path + ":2: field 1 'timestamp [ns]': expected an integer, got '14036365797685555.20'");
}

TEST_F(AslDatasetTest, RejectsNonIncreasingTimestamps) {
  const std::string imu = mav0_ + "/imu0/data.csv";
  WriteText(imu, std::string(kImuHeader) + kImuLines +
                     "1403636579763555584,0.1,0.2,0.3,1,2,3\n");  // a duplicate of line 3
  EXPECT_EQ(OpenError().message(),
            imu + ":4: timestamp 1403636579763555584 does not increase (line 3 has "
                  "1403636579763555584)");
  WriteText(imu, std::string(kImuHeader) + kImuLines);

  const std::string cam = mav0_ + "/cam1/data.csv";
  WriteText(cam, "#timestamp [ns],filename\n2000,2000.png\n1000,1000.png\n");
  EXPECT_EQ(OpenError().message(),
            cam + ":3: timestamp 1000 does not increase (line 2 has 2000)");
}

TEST_F(AslDatasetTest, RejectsMissingFiles) {
  std::filesystem::remove(mav0_ + "/imu0/data.csv");
  EXPECT_EQ(OpenError().message(), mav0_ + "/imu0/data.csv: cannot open file");
  std::filesystem::remove(mav0_ + "/cam1/sensor.yaml");
  EXPECT_EQ(OpenError().message(), mav0_ + "/cam1/sensor.yaml: cannot open yaml file");
  EXPECT_EQ(AslDataset::Open(dir_.Join("nowhere")).status().message(),
            dir_.Join("nowhere") + ": no such folder");
}

TEST_F(AslDatasetTest, RejectsAnEmptyFilename) {
  const std::string cam = mav0_ + "/cam0/data.csv";
  WriteText(cam, "#timestamp [ns],filename\n1000,\n");
  EXPECT_EQ(OpenError().message(), cam + ":2: field 2 'filename' is empty");
}

}  // namespace
}  // namespace longmap::io
