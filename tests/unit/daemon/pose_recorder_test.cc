// The pose files of `longmapd --record-poses`: what goes in (frames, stamps mapped to the source's
// clock with the rig's time offset), that nothing appears under the final names before a clean
// Finish, and that the temporaries a dead recorder left are removed by the next one.

#include "daemon/pose_recorder.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/io/trajectory.h"
#include "tests/testing/pose_matchers.h"
#include "tests/testing/temp_dir_test.h"

namespace longmap::daemon {
namespace {

namespace fs = std::filesystem;

class PoseRecorderTest : public testing::TempDirTest {
 protected:
  std::vector<std::string> Files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
};

core::SE3 Pose(int i) {
  return core::SE3(core::ExpSO3(Eigen::Vector3d(0.01 * i, -0.02 * i, 0.3 + 0.05 * i)),
                   Eigen::Vector3d(0.1 * i, 2.0 - 0.3 * i, 0.25 * i * i));
}

TEST(PoseRecorderPathTest, TheOdomFileIsBesideWithOdomBeforeTheExtension) {
  EXPECT_EQ(PoseRecorder::OdomPath("/runs/poses.csv"), "/runs/poses.odom.csv");
  EXPECT_EQ(PoseRecorder::OdomPath("poses"), "poses.odom");
  EXPECT_EQ(PoseRecorder::OdomPath("a.b/run.txt"), "a.b/run.odom.txt");
}

TEST_F(PoseRecorderTest, WritesBothFramesOnTheSourceClockAndOnlyAtFinish) {
  // The source's clock runs 1000 s behind the host's; the rig's IMU is 2 ms after its cameras.
  const core::TimeNs host_minus_source_ns = 1000 * core::kNsPerSecond;
  const core::TimeNs offset_ns = 2 * core::kNsPerMillisecond;
  std::vector<core::TimeNs> mapped_stamps;  // what the clock was asked
  const SourceTimeFn source_time = [&](core::TimeNs t) -> std::optional<core::TimeNs> {
    mapped_stamps.push_back(t);
    return t - host_minus_source_ns;
  };
  const std::string path = Path("poses.csv");
  auto recorder = PoseRecorder::Create(path, source_time, offset_ns);
  ASSERT_TRUE(recorder.ok()) << recorder.status().ToString();
  const core::TimeNs t0_ns = 2000 * core::kNsPerSecond;
  for (int i = 0; i < 50; ++i) {
    const core::TimeNs t_ns = t0_ns + i * 50 * core::kNsPerMillisecond;
    if (i >= 20) (*recorder)->Record(PoseFrame::kMap, t_ns, Pose(i));
    (*recorder)->Record(PoseFrame::kOdom, t_ns, Pose(i).Inverse());
  }
  // Never under the final names before a clean finish.
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(PoseRecorder::OdomPath(path)));
  ASSERT_TRUE((*recorder)->Finish().ok());
  EXPECT_EQ(Files(), (std::vector<std::string>{"poses.csv", "poses.odom.csv"}));
  const PoseRecorderCounters counters = (*recorder)->counters();
  EXPECT_EQ(counters.map_poses, 30u);
  EXPECT_EQ(counters.odom_poses, 50u);
  EXPECT_EQ(counters.dropped, 0u);
  EXPECT_EQ(counters.unmapped, 0u);
  // The clock maps camera times: pose stamp - offset.
  ASSERT_FALSE(mapped_stamps.empty());
  EXPECT_EQ(mapped_stamps.front(), t0_ns - offset_ns);

  const auto map = io::ReadTrajectoryDetectingFormat(path);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ(map->source_format, io::TrajectoryFormat::kEuroc);
  ASSERT_EQ(map->poses.size(), 30u);
  const auto odom = io::ReadTrajectory(PoseRecorder::OdomPath(path), io::TrajectoryFormat::kEuroc);
  ASSERT_TRUE(odom.ok()) << odom.status().ToString();
  ASSERT_EQ(odom->poses.size(), 50u);
  for (int i = 0; i < 50; ++i) {
    // SourceTime(t - offset) + offset = t - 1000 s.
    const core::TimeNs want_ns = t0_ns + i * 50 * core::kNsPerMillisecond - host_minus_source_ns;
    EXPECT_EQ(odom->poses[i].t_ns, want_ns) << i;
    EXPECT_TRUE(testing::PosesNear(odom->poses[i].T_W_B, Pose(i).Inverse(), 1e-12, 1e-12)) << i;
    if (i >= 20) {
      EXPECT_EQ(map->poses[i - 20].t_ns, want_ns) << i;
      EXPECT_TRUE(testing::PosesNear(map->poses[i - 20].T_W_B, Pose(i), 1e-12, 1e-12)) << i;
    }
  }
  EXPECT_FALSE((*recorder)->Finish().ok());  // once
}

TEST_F(PoseRecorderTest, WithoutASourceClockStampsAreKeptAndUnmappableOnesAreCounted) {
  {
    auto recorder = PoseRecorder::Create(Path("live.csv"), SourceTimeFn(), 5);
    ASSERT_TRUE(recorder.ok());
    (*recorder)->Record(PoseFrame::kOdom, 123456789, Pose(1));
    ASSERT_TRUE((*recorder)->Finish().ok());
    const auto odom = io::ReadTrajectory(Path("live.odom.csv"), io::TrajectoryFormat::kEuroc);
    ASSERT_TRUE(odom.ok());
    EXPECT_EQ(odom->poses.at(0).t_ns, 123456789);
  }
  // A source clock that cannot map a stamp (before its first delivery): the pose is left out.
  const SourceTimeFn odd_only = [](core::TimeNs t) -> std::optional<core::TimeNs> {
    if (t % 2 == 0) return std::nullopt;
    return t;
  };
  auto recorder = PoseRecorder::Create(Path("replay.csv"), odd_only, 0);
  ASSERT_TRUE(recorder.ok());
  for (int i = 1; i <= 10; ++i) (*recorder)->Record(PoseFrame::kOdom, i, Pose(i));
  ASSERT_TRUE((*recorder)->Finish().ok());
  EXPECT_EQ((*recorder)->counters().odom_poses, 5u);
  EXPECT_EQ((*recorder)->counters().unmapped, 5u);
}

TEST_F(PoseRecorderTest, EveryRecordedPoseIsWrittenOrCountedAsDropped) {
  // Far more poses than the ring holds, as fast as possible: whatever the writer's timing, each
  // one is in the file or in `dropped`, never lost silently.
  auto recorder = PoseRecorder::Create(Path("burst.csv"), SourceTimeFn(), 0);
  ASSERT_TRUE(recorder.ok());
  const int n = 5 * static_cast<int>(PoseRecorder::kCapacity);
  for (int i = 0; i < n; ++i) (*recorder)->Record(PoseFrame::kOdom, i + 1, Pose(i));
  ASSERT_TRUE((*recorder)->Finish().ok());
  const PoseRecorderCounters counters = (*recorder)->counters();
  EXPECT_EQ(counters.odom_poses + counters.dropped, static_cast<uint64_t>(n));
  const auto odom = io::ReadTrajectory(Path("burst.odom.csv"), io::TrajectoryFormat::kEuroc);
  ASSERT_TRUE(odom.ok());
  EXPECT_EQ(odom->poses.size(), counters.odom_poses);
  (*recorder)->Record(PoseFrame::kOdom, n + 1, Pose(0));  // after Finish: dropped, not written
  EXPECT_EQ((*recorder)->counters().dropped, counters.dropped + 1);
}

TEST_F(PoseRecorderTest, DestroyedWithoutFinishLeavesNoFile) {
  {
    auto recorder = PoseRecorder::Create(Path("poses.csv"), SourceTimeFn(), 0);
    ASSERT_TRUE(recorder.ok());
    (*recorder)->Record(PoseFrame::kOdom, 1, Pose(1));
  }
  EXPECT_TRUE(Files().empty());
}

TEST_F(PoseRecorderTest, TheNextRecorderRemovesTheTemporariesOfOneThatDied) {
  const std::string path = Path("poses.csv");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto recorder = PoseRecorder::Create(path, SourceTimeFn(), 0);
    if (!recorder.ok()) _exit(2);
    (*recorder)->Record(PoseFrame::kOdom, 1, Pose(1));
    _exit(0);  // dies without Finish and without destructors: a crash
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(Files().size(), 2u);  // the two temporaries
  EXPECT_FALSE(fs::exists(path));

  auto recorder = PoseRecorder::Create(path, SourceTimeFn(), 0);
  ASSERT_TRUE(recorder.ok());
  (*recorder)->Record(PoseFrame::kOdom, 7, Pose(7));
  ASSERT_TRUE((*recorder)->Finish().ok());
  EXPECT_EQ(Files(), (std::vector<std::string>{"poses.csv", "poses.odom.csv"}));
}

TEST_F(PoseRecorderTest, AnUnwritableFolderIsAnErrorNamingTheFile) {
  const std::string path = Path("missing_dir/poses.csv");
  auto recorder = PoseRecorder::Create(path, SourceTimeFn(), 0);
  ASSERT_FALSE(recorder.ok());
  EXPECT_NE(recorder.status().message().find(path), std::string::npos)
      << recorder.status().ToString();
}

}  // namespace
}  // namespace longmap::daemon
