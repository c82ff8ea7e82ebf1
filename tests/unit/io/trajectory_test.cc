#include "shared/io/trajectory.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::io {
namespace {

class TrajectoryIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_trajectory_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& contents) {
    const std::string path = dir_ / name;
    EXPECT_TRUE(core::WriteFileAtomically(path, contents).ok());
    return path;
  }
  // The message of the error that reading `contents` as `format` gives; "" when it reads.
  std::string ReadError(const std::string& contents, TrajectoryFormat format) {
    const std::string path = Write("bad.txt", contents);
    const core::Expected<Trajectory> read = ReadTrajectory(path, format);
    if (read.ok()) return "";
    EXPECT_EQ(read.status().code(), core::StatusCode::kParseError);
    const std::string prefix = path + ":";
    const std::string& message = read.status().message();
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;  // names the file
    return message.substr(prefix.size());
  }

  static Trajectory RandomTrajectory(size_t n, bool with_euroc_state) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-10.0, 10.0);
    Trajectory trajectory;
    core::TimeNs t_ns = 1403636579763555527;  // a EuRoC-like stamp: 19 digits
    for (size_t i = 0; i < n; ++i) {
      StampedPose pose;
      pose.t_ns = t_ns;
      t_ns += 5'000'001 + static_cast<core::TimeNs>(i);
      pose.T_W_B = core::SE3(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)),
                             Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e3);
      if (with_euroc_state) {
        pose.v_W = Eigen::Vector3d(u(rng), u(rng), u(rng));
        pose.gyro_bias = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-3;
        pose.accel_bias = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-2;
      }
      trajectory.poses.push_back(pose);
    }
    return trajectory;
  }

  std::filesystem::path dir_;
};

// Written numbers read back to the same doubles, timestamps to the same ns.
void ExpectSamePoses(const Trajectory& a, const Trajectory& b, bool compare_times) {
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) {
    if (compare_times) {
      EXPECT_EQ(a.poses[i].t_ns, b.poses[i].t_ns) << i;
    }
    EXPECT_TRUE(testing::PosesNear(a.poses[i].T_W_B, b.poses[i].T_W_B, 1e-12, 1e-12)) << i;
  }
}

TEST_F(TrajectoryIoTest, TumRoundTripIsExact) {
  const Trajectory written = RandomTrajectory(50, false);
  const std::string path = dir_ / "traj.tum";
  ASSERT_TRUE(WriteTrajectory(path, written, TrajectoryFormat::kTum).ok());
  const core::Expected<Trajectory> read = ReadTrajectory(path, TrajectoryFormat::kTum);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->source_format, TrajectoryFormat::kTum);
  ExpectSamePoses(written, *read, true);
  for (size_t i = 0; i < written.poses.size(); ++i) {
    EXPECT_EQ(read->poses[i].T_W_B.t(), written.poses[i].T_W_B.t()) << "bit-exact positions";
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);  // no temp file left
}

TEST_F(TrajectoryIoTest, EurocRoundTripKeepsVelocityAndBiases) {
  const Trajectory written = RandomTrajectory(20, true);
  const std::string path = dir_ / "data.csv";
  ASSERT_TRUE(WriteTrajectory(path, written, TrajectoryFormat::kEuroc).ok());
  const core::Expected<Trajectory> read = ReadTrajectory(path, TrajectoryFormat::kEuroc);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSamePoses(written, *read, true);
  for (size_t i = 0; i < written.poses.size(); ++i) {
    ASSERT_TRUE(read->poses[i].v_W && read->poses[i].gyro_bias && read->poses[i].accel_bias);
    EXPECT_EQ(*read->poses[i].v_W, *written.poses[i].v_W);
    EXPECT_EQ(*read->poses[i].gyro_bias, *written.poses[i].gyro_bias);
    EXPECT_EQ(*read->poses[i].accel_bias, *written.poses[i].accel_bias);
  }
  // Without the state, the 8-field pose-only form.
  const Trajectory poses_only = RandomTrajectory(5, false);
  ASSERT_TRUE(WriteTrajectory(path, poses_only, TrajectoryFormat::kEuroc).ok());
  const core::Expected<Trajectory> reread = ReadTrajectory(path, TrajectoryFormat::kEuroc);
  ASSERT_TRUE(reread.ok()) << reread.status().ToString();
  ExpectSamePoses(poses_only, *reread, true);
  EXPECT_FALSE(reread->poses[0].v_W.has_value());
}

TEST_F(TrajectoryIoTest, HeaderAndLinesAreTheWholeFormattedText) {
  for (const bool with_state : {false, true}) {
    const Trajectory trajectory = RandomTrajectory(4, with_state);
    for (const TrajectoryFormat format :
         {TrajectoryFormat::kTum, TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
      std::string streamed = FormatTrajectoryHeader(format, with_state);
      for (const StampedPose& pose : trajectory.poses) {
        AppendTrajectoryLine(pose, format, with_state, &streamed);
      }
      EXPECT_EQ(streamed, FormatTrajectory(trajectory, format))
          << TrajectoryFormatName(format) << (with_state ? " with state" : "");
    }
  }
}

TEST_F(TrajectoryIoTest, KittiRoundTripNumbersPosesByIndex) {
  const Trajectory written = RandomTrajectory(10, false);
  const std::string path = dir_ / "poses.txt";
  ASSERT_TRUE(WriteTrajectory(path, written, TrajectoryFormat::kKitti).ok());
  const core::Expected<Trajectory> read = ReadTrajectory(path, TrajectoryFormat::kKitti);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSamePoses(written, *read, false);
  for (size_t i = 0; i < read->poses.size(); ++i) EXPECT_EQ(read->poses[i].t_ns, int64_t(i));
}

TEST_F(TrajectoryIoTest, ReadsTheEurocGroundTruthLayout) {
  // The header and first line of EuRoC MH_01's state_groundtruth_estimate0/data.csv.
  const std::string path = Write(
      "data.csv",
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
      "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
      "b_a_RS_S_z [m s^-2]\r\n"
      "1403636580838555648,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,-0.082152,"
      "-0.027876,0.033207,0.800006,-0.003172,0.021267,0.078502,-0.025266,0.136696,0.075593\r\n");
  EXPECT_EQ(DetectTrajectoryFormat(path).value(), TrajectoryFormat::kEuroc);
  const core::Expected<Trajectory> read = ReadTrajectoryDetectingFormat(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->poses.size(), 1u);
  const StampedPose& pose = read->poses[0];
  EXPECT_EQ(pose.t_ns, 1403636580838555648);
  EXPECT_EQ(pose.T_W_B.t(), Eigen::Vector3d(4.688319, -1.786938, 0.783338));
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(0.534108, -0.153029, -0.827383, -0.082152).normalized();
  EXPECT_NEAR(pose.T_W_B.q().angularDistance(q), 0.0, 1e-12);  // w first
  EXPECT_EQ(*pose.v_W, Eigen::Vector3d(-0.027876, 0.033207, 0.800006));
  EXPECT_EQ(*pose.gyro_bias, Eigen::Vector3d(-0.003172, 0.021267, 0.078502));
  EXPECT_EQ(*pose.accel_bias, Eigen::Vector3d(-0.025266, 0.136696, 0.075593));
}

TEST_F(TrajectoryIoTest, TumTimesAreParsedExactlyAndCommentsSkipped) {
  const std::string path = Write("t.tum",
                                 "# t tx ty tz qx qy qz qw\n\n"
                                 "1403636579.763555527 1 2 3 0 0 0 1\n"
                                 "   # an indented comment\n"
                                 "1403636579.7635555275 1 2 3 0 0 0 1\n"  // rounds up to ...528
                                 "1403636580 1 2 3 0 0 0 1\n"
                                 "1.4036365805e9 1 2 3 0 0 0 1\n");
  const core::Expected<Trajectory> read = ReadTrajectory(path, TrajectoryFormat::kTum);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->poses.size(), 4u);
  EXPECT_EQ(read->poses[0].t_ns, 1403636579763555527);
  EXPECT_EQ(read->poses[1].t_ns, 1403636579763555528);
  EXPECT_EQ(read->poses[2].t_ns, 1403636580000000000);
  EXPECT_EQ(read->poses[3].t_ns, 1403636580500000000);
  // qx qy qz qw order: (0 0 1 0) is 180 degrees about z.
  const std::string rotated = Write("r.tum", "0.5 0 0 0 0 0 1 0\n");
  const Trajectory r = ReadTrajectory(rotated, TrajectoryFormat::kTum).value();
  EXPECT_EQ(r.poses[0].t_ns, 500'000'000);
  EXPECT_NEAR(r.poses[0].T_W_B.R()(0, 0), -1.0, 1e-15);
}

TEST_F(TrajectoryIoTest, KittiRotationIsProjectedOntoSO3) {
  // A rotation of 90 degrees about z printed with 4 decimals and a slight skew.
  const std::string path = Write("k.txt", "0.0001 -1 0 1.5  1 0.0002 0 -2  0 0 1.0001 3\n");
  const Trajectory read = ReadTrajectory(path, TrajectoryFormat::kKitti).value();
  const Eigen::Matrix3d R = read.poses[0].T_W_B.R();
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(R(1, 0), 1.0, 1e-6);
  EXPECT_EQ(read.poses[0].T_W_B.t(), Eigen::Vector3d(1.5, -2, 3));
}

TEST_F(TrajectoryIoTest, DetectsEachFormat) {
  EXPECT_EQ(DetectTrajectoryFormat(Write("a", "# c\n1 0 0 0 0 0 0 1\n")).value(),
            TrajectoryFormat::kTum);
  EXPECT_EQ(DetectTrajectoryFormat(Write("b", "1 0 0 0 0 1 0 0 0 0 1 0\n")).value(),
            TrajectoryFormat::kKitti);
  EXPECT_EQ(DetectTrajectoryFormat(Write("c", "#timestamp,x\n1,0,0,0,1,0,0,0\n")).value(),
            TrajectoryFormat::kEuroc);
  const std::string five = Write("d", "\n1 2 3 4 5\n");
  EXPECT_EQ(DetectTrajectoryFormat(five).status().message(),
            five +
                ":2: cannot detect the trajectory format: 5 whitespace-separated fields, "
                "expected 8 (TUM) or 12 (KITTI), or comma-separated fields (EuRoC)");
  const std::string empty = Write("e", "# only a comment\n");
  EXPECT_EQ(DetectTrajectoryFormat(empty).status().message(), empty + ": no poses");
}

TEST_F(TrajectoryIoTest, FormatNames) {
  for (TrajectoryFormat f :
       {TrajectoryFormat::kTum, TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
    EXPECT_EQ(TrajectoryFormatFromName(TrajectoryFormatName(f)).value(), f);
  }
  EXPECT_EQ(TrajectoryFormatFromName("csv").status().message(),
            "unknown trajectory format 'csv', expected tum, kitti or euroc");
}

TEST_F(TrajectoryIoTest, MissingFileIsNamed) {
  const std::string path = dir_ / "missing.txt";
  const core::Expected<Trajectory> read = ReadTrajectory(path, TrajectoryFormat::kTum);
  EXPECT_EQ(read.status().code(), core::StatusCode::kNotFound);
  EXPECT_EQ(read.status().message(), path + ": cannot open file");
  EXPECT_EQ(ReadTrajectoryDetectingFormat(path).status().message(), path + ": cannot open file");
}

TEST_F(TrajectoryIoTest, WriteIntoMissingDirectoryFails) {
  const Trajectory trajectory = RandomTrajectory(2, false);
  EXPECT_FALSE(
      WriteTrajectory((dir_ / "no" / "t.tum").string(), trajectory, TrajectoryFormat::kTum).ok());
}

TEST_F(TrajectoryIoTest, MalformedTumLinesAreRejectedWithFileLineAndField) {
  EXPECT_EQ(ReadError("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "2: TUM: expected 8 fields 't tx ty tz qx qy qz qw', got 7");
  EXPECT_EQ(ReadError("0 0 abc 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "1: field 3 'ty': expected a finite number, got 'abc'");
  EXPECT_EQ(ReadError("x1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "1: field 1 't': expected a finite number, got 'x1'");
  EXPECT_EQ(ReadError("0 0 0 nan 0 0 0 1\n", TrajectoryFormat::kTum),
            "1: field 4 'tz': expected a finite number, got 'nan'");
  EXPECT_EQ(ReadError("2 0 0 0 0 0 0 1\n# c\n1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "3: timestamp 1.000000000 s is not after the previous one (2.000000000 s)");
  EXPECT_EQ(ReadError("1 0 0 0 0 0 0 0.5\n", TrajectoryFormat::kTum),
            "1: quaternion (w 0.500000, x 0.000000, y 0.000000, z 0.000000) has norm 0.500000, "
            "expected 1");
}

TEST_F(TrajectoryIoTest, EmptyFileHasNoPoses) {
  const std::string path = Write("empty.tum", "\n# nothing\n");
  EXPECT_EQ(ReadTrajectory(path, TrajectoryFormat::kTum).status().message(), path + ": no poses");
}

TEST_F(TrajectoryIoTest, MalformedKittiAndEurocLinesAreRejected) {
  EXPECT_EQ(ReadError("1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti),
            "1: KITTI: expected 12 numbers (row-major 3x4 [R|t]), got 11");
  EXPECT_EQ(ReadError("1 0 0 0 0 1 0 0 0 0 1 q\n", TrajectoryFormat::kKitti),
            "1: field 12 'tz': expected a finite number, got 'q'");
  EXPECT_EQ(ReadError("1 0 0 0 0 1 0 0 0 0 -1 0\n", TrajectoryFormat::kKitti),
            "1: KITTI: the 3x3 block is not a rotation (|R^T R - I| = 0.000000, det = -1.000000)");
  EXPECT_EQ(ReadError("2 0 0 0 0 2 0 0 0 0 2 0\n", TrajectoryFormat::kKitti),
            "1: KITTI: the 3x3 block is not a rotation (|R^T R - I| = 5.196152, det = 8.000000)");
  EXPECT_EQ(ReadError("#h\n1,0,0,0,1,0,0\n", TrajectoryFormat::kEuroc),
            "2: EuRoC: expected 17 comma-separated fields (ground truth) or 8 (timestamp, "
            "position, quaternion w x y z), got 7");
  EXPECT_EQ(ReadError("1.5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "1: field 1 'timestamp' [ns]: expected an integer, got '1.5'");
  EXPECT_EQ(ReadError("1,0,0,0,1,0,,0\n", TrajectoryFormat::kEuroc),
            "1: field 7 'q_RS_y': expected a finite number, got ''");
  EXPECT_EQ(
      ReadError("1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n", TrajectoryFormat::kEuroc),
      "2: EuRoC: 17 fields, but line 1 has 8");
  EXPECT_EQ(ReadError("5,0,0,0,1,0,0,0\n5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "2: timestamp 5 ns is not after the previous one (5 ns)");
}

TEST(InterpolatePoseTest, InterpolatesInsideGapsUpToTheLimitAndNowhereElse) {
  Trajectory t;
  const core::SE3 a(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, 0.0));
  const core::SE3 b(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())),
                    Eigen::Vector3d(2.0, 0.0, 0.0));
  const core::SE3 c(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2.0, 4.0, 0.0));
  t.poses = {{100, a, std::nullopt, std::nullopt, std::nullopt},
             {200, b, std::nullopt, std::nullopt, std::nullopt},
             {1200, c, std::nullopt, std::nullopt, std::nullopt}};
  // A quarter of the way from a to b: position and yaw a quarter along.
  const std::optional<core::SE3> q = InterpolatePose(t, 125, /*max_gap_ns=*/100);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->t().x(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(q->q()).angle(), 0.05, 1e-12);
  // Exact stamps are the poses themselves, also the first and the last.
  EXPECT_NEAR(InterpolatePose(t, 100, 100)->t().x(), 0.0, 0.0);
  EXPECT_NEAR(InterpolatePose(t, 1200, 100)->t().y(), 4.0, 0.0);
  // The 1000 ns gap b -> c is beyond a 100 ns limit, within the default (none).
  EXPECT_FALSE(InterpolatePose(t, 700, 100).has_value());
  ASSERT_TRUE(InterpolatePose(t, 700).has_value());
  EXPECT_NEAR(InterpolatePose(t, 700)->t().y(), 2.0, 1e-12);
  // Outside the trajectory.
  EXPECT_FALSE(InterpolatePose(t, 99).has_value());
  EXPECT_FALSE(InterpolatePose(t, 1201).has_value());
  EXPECT_FALSE(InterpolatePose(Trajectory{}, 100).has_value());
}

}  // namespace
}  // namespace longmap::io
