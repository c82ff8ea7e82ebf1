// Map files: a lossless round trip, clean errors on every truncation and corruption, and a save
// killed half-way that leaves the previous file loadable.

#include "shared/map/storage.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include <zlib.h>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"
#include "shared/map/consistency.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::map {
namespace {

void ExpectPosesIdentical(const core::SE3& a, const core::SE3& b) {
  // SE3 renormalizes its quaternion on construction, which may move the last bit.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.q().coeffs()[i], b.q().coeffs()[i], 1e-15);
  EXPECT_EQ(a.t(), b.t());
}

void ExpectMapsEqual(const Map& a, const Map& b) {
  ASSERT_EQ(a.mission_ids(), b.mission_ids());
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_landmarks(), b.num_landmarks());
  ASSERT_EQ(a.num_edges(), b.num_edges());
  ASSERT_EQ(a.num_observations(), b.num_observations());
  for (const MissionId& id : a.mission_ids()) {
    const Mission& ma = a.mission(id);
    const Mission& mb = b.mission(id);
    EXPECT_EQ(ma.name, mb.name);
    EXPECT_EQ(ma.base_frame_known, mb.base_frame_known);
    ExpectPosesIdentical(ma.T_G_M, mb.T_G_M);
    EXPECT_EQ(ma.T_G_M_covariance, mb.T_G_M_covariance);
    EXPECT_EQ(ma.rig.label, mb.rig.label);
    EXPECT_EQ(ma.rig.time_offset_ns, mb.rig.time_offset_ns);
    EXPECT_EQ(ma.rig.imu.rate_hz, mb.rig.imu.rate_hz);
    EXPECT_EQ(ma.rig.imu.noise.gyro_random_walk, mb.rig.imu.noise.gyro_random_walk);
    ASSERT_EQ(ma.rig.cameras.size(), mb.rig.cameras.size());
    for (size_t c = 0; c < ma.rig.cameras.size(); ++c) {
      EXPECT_EQ(ma.rig.cameras[c].label, mb.rig.cameras[c].label);
      EXPECT_EQ(ma.rig.cameras[c].camera.type(), mb.rig.cameras[c].camera.type());
      EXPECT_EQ(ma.rig.cameras[c].camera.params(), mb.rig.cameras[c].camera.params());
      ExpectPosesIdentical(ma.rig.cameras[c].T_I_C, mb.rig.cameras[c].T_I_C);
    }
    EXPECT_EQ(a.MissionVertices(id), b.MissionVertices(id));
  }
  for (const auto& [id, va] : a.vertices()) {
    ASSERT_TRUE(b.HasVertex(id));
    const Vertex& vb = b.vertex(id);
    EXPECT_EQ(va.mission_id, vb.mission_id);
    EXPECT_EQ(va.t_ns, vb.t_ns);
    ExpectPosesIdentical(va.T_M_I, vb.T_M_I);
    EXPECT_EQ(va.v_M, vb.v_M);
    EXPECT_EQ(va.accel_bias, vb.accel_bias);
    EXPECT_EQ(va.gyro_bias, vb.gyro_bias);
    ASSERT_EQ(va.T_W_I_ground_truth.has_value(), vb.T_W_I_ground_truth.has_value());
    if (va.T_W_I_ground_truth) ExpectPosesIdentical(*va.T_W_I_ground_truth, *vb.T_W_I_ground_truth);
    ASSERT_EQ(va.frames.size(), vb.frames.size());
    for (size_t c = 0; c < va.frames.size(); ++c) {
      const VisualFrame& fa = va.frames[c];
      const VisualFrame& fb = vb.frames[c];
      ASSERT_EQ(fa.size(), fb.size());
      for (size_t k = 0; k < fa.size(); ++k) {
        EXPECT_EQ(fa.keypoints[k].uv_px, fb.keypoints[k].uv_px);
        EXPECT_EQ(fa.keypoints[k].scale_px, fb.keypoints[k].scale_px);
        EXPECT_EQ(fa.keypoints[k].orientation_rad, fb.keypoints[k].orientation_rad);
        EXPECT_EQ(fa.keypoints[k].uncertainty_px, fb.keypoints[k].uncertainty_px);
      }
      EXPECT_EQ(fa.descriptors, fb.descriptors);
      EXPECT_EQ(fa.track_ids, fb.track_ids);
      EXPECT_EQ(fa.landmark_ids, fb.landmark_ids);
    }
  }
  auto sorted = [](std::vector<Observation> o) {
    std::sort(o.begin(), o.end(), [](const Observation& x, const Observation& y) {
      return std::tie(x.vertex_id, x.camera_index, x.keypoint_index) <
             std::tie(y.vertex_id, y.camera_index, y.keypoint_index);
    });
    return o;
  };
  for (const auto& [id, la] : a.landmarks()) {
    ASSERT_TRUE(b.HasLandmark(id));
    const Landmark& lb = b.landmark(id);
    EXPECT_EQ(la.mission_id, lb.mission_id);
    EXPECT_EQ(la.p_M, lb.p_M);
    EXPECT_EQ(la.quality, lb.quality);
    EXPECT_EQ(la.covariance_M, lb.covariance_M);
    EXPECT_EQ(sorted(la.observations), sorted(lb.observations));
  }
  for (const auto& [id, ea] : a.edges()) {
    ASSERT_TRUE(b.HasEdge(id));
    const Edge& eb = b.edge(id);
    EXPECT_EQ(ea.from, eb.from);
    EXPECT_EQ(ea.to, eb.to);
    ASSERT_EQ(ea.type(), eb.type());
    if (const auto* imu = std::get_if<ImuEdge>(&ea.data)) {
      const auto& other = std::get<ImuEdge>(eb.data).samples;
      ASSERT_EQ(imu->samples.size(), other.size());
      for (size_t i = 0; i < other.size(); ++i) {
        EXPECT_EQ(imu->samples[i].t_ns, other[i].t_ns);
        EXPECT_EQ(imu->samples[i].accel_mps2, other[i].accel_mps2);
        EXPECT_EQ(imu->samples[i].gyro_radps, other[i].gyro_radps);
      }
    } else if (const auto* rel = std::get_if<RelativePoseEdge>(&ea.data)) {
      ExpectPosesIdentical(rel->T_A_B, std::get<RelativePoseEdge>(eb.data).T_A_B);
      EXPECT_EQ(rel->covariance, std::get<RelativePoseEdge>(eb.data).covariance);
    } else {
      const auto& lc = std::get<LoopClosureEdge>(ea.data);
      const auto& lc_b = std::get<LoopClosureEdge>(eb.data);
      ExpectPosesIdentical(lc.T_A_B, lc_b.T_A_B);
      EXPECT_EQ(lc.covariance, lc_b.covariance);
      EXPECT_EQ(lc.switch_variable, lc_b.switch_variable);
      EXPECT_EQ(lc.switch_variance, lc_b.switch_variance);
    }
  }
}

class StorageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("longmap_storage_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    testing::SyntheticMapOptions options;
    options.num_missions = 2;
    options.num_cameras = 2;
    options.vertices_per_mission = 25;
    options.landmarks_per_m = 15.0;
    synthetic_ = testing::BuildSyntheticMap(options, &ids_);
    Map& map = synthetic_.map;
    // Exercise every optional field and edge type.
    const auto& order = map.MissionVertices(map.mission_ids()[0]);
    LoopClosureEdge lc;
    lc.T_A_B = core::SE3(core::ExpSO3(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
    lc.switch_variable = 0.25;
    lc.covariance(0, 5) = 0.125;
    ASSERT_TRUE(map.AddEdge(Edge{ids_.Next<EdgeId>(), order[2], order[20], lc}).ok());
    Landmark& l = map.MutableLandmark(map.landmarks().begin()->first);
    l.quality = LandmarkQuality::kGood;
    l.covariance_M = Eigen::Matrix3d::Identity() * 0.01;
    l.covariance_M->coeffRef(1, 2) = 0.003;
    map.MutableMission(map.mission_ids()[1]).rig.time_offset_ns = -1234;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Read(const std::string& path) { return core::ReadFileToString(path).value(); }
  static void Write(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  }

  IdGenerator ids_{11};
  testing::SyntheticMap synthetic_;
  std::filesystem::path dir_;
};

TEST_F(StorageTest, RoundTripIsLossless) {
  const std::string path = Path("map.lmap");
  ASSERT_TRUE(SaveMap(synthetic_.map, path).ok());
  const auto loaded = LoadMap(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ExpectMapsEqual(synthetic_.map, *loaded);
  EXPECT_TRUE(CheckConsistency(*loaded).ok());
  // A loaded map saves to a file of the same size that loads to the same map (landmark and edge
  // sections follow hash-table order, so the bytes themselves may be permuted).
  ASSERT_TRUE(SaveMap(*loaded, Path("again.lmap")).ok());
  EXPECT_EQ(Read(path).size(), Read(Path("again.lmap")).size());
  ExpectMapsEqual(*loaded, LoadMap(Path("again.lmap")).value());
}

TEST_F(StorageTest, EmptyMapRoundTrips) {
  ASSERT_TRUE(SaveMap(Map(), Path("empty.lmap")).ok());
  const auto loaded = LoadMap(Path("empty.lmap"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->num_missions(), 0u);
}

TEST_F(StorageTest, EveryTruncationIsACleanError) {
  const std::string path = Path("map.lmap");
  ASSERT_TRUE(SaveMap(synthetic_.map, path).ok());
  const std::string bytes = Read(path);
  std::mt19937_64 rng(1);
  std::vector<size_t> cuts = {0, 1, 15, 16, 17, 28, bytes.size() - 1, bytes.size() - 4};
  while (cuts.size() < 100) cuts.push_back(rng() % bytes.size());
  const std::string cut_path = Path("cut.lmap");
  for (const size_t cut : cuts) {
    Write(cut_path, bytes.substr(0, cut));
    const auto loaded = LoadMap(cut_path);
    ASSERT_FALSE(loaded.ok()) << "cut at " << cut;
    EXPECT_EQ(loaded.status().message().rfind(cut_path + ": ", 0), 0u) << loaded.status().message();
    EXPECT_TRUE(loaded.status().code() == core::StatusCode::kCorrupt) << loaded.status().ToString();
  }
  Write(cut_path, bytes.substr(0, 3));
  EXPECT_EQ(LoadMap(cut_path).status().message(),
            cut_path + ": 3 bytes, too short for a map file header (truncated file)");
}

TEST_F(StorageTest, EveryFlippedByteIsACleanError) {
  const std::string path = Path("map.lmap");
  ASSERT_TRUE(SaveMap(synthetic_.map, path).ok());
  const std::string bytes = Read(path);
  std::mt19937_64 rng(2);
  const std::string bad_path = Path("bad.lmap");
  for (int trial = 0; trial < 100; ++trial) {
    std::string corrupted = bytes;
    const size_t at = trial < 16 ? static_cast<size_t>(trial) : rng() % bytes.size();
    corrupted[at] = static_cast<char>(corrupted[at] ^ (1 + rng() % 255));
    Write(bad_path, corrupted);
    const auto loaded = LoadMap(bad_path);
    ASSERT_FALSE(loaded.ok()) << "flip at " << at;
    EXPECT_EQ(loaded.status().message().rfind(bad_path + ": ", 0), 0u);
  }
}

TEST_F(StorageTest, WrongTypeAndMissingFilesAreRejectedByName) {
  const std::string text = Path("notes.txt");
  Write(text, "this is a text file, not a map; it is long enough to hold a header\n");
  EXPECT_EQ(LoadMap(text).status().message(), text + ": not a map file (wrong magic)");
  EXPECT_EQ(LoadMap(Path("missing.lmap")).status().code(), core::StatusCode::kNotFound);
  EXPECT_FALSE(LoadMap(dir_.string()).ok());  // a directory
}

TEST_F(StorageTest, AnotherVersionIsRejectedWithItsNumber) {
  const std::string path = Path("map.lmap");
  ASSERT_TRUE(SaveMap(synthetic_.map, path).ok());
  std::string bytes = Read(path);
  const uint32_t version = kMapFormatVersion + 1;
  std::memcpy(bytes.data() + 8, &version, 4);
  const uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(bytes.data()), 12));
  std::memcpy(bytes.data() + 12, &crc, 4);
  Write(path, bytes);
  const auto loaded = LoadMap(path);
  EXPECT_EQ(loaded.status().code(), core::StatusCode::kUnsupported);
  EXPECT_EQ(loaded.status().message(), path + ": map version " + std::to_string(version) +
                                           " not supported, this build reads version " +
                                           std::to_string(kMapFormatVersion));
}

TEST_F(StorageTest, SaveKilledMidwayLeavesThePreviousFile) {
  // The previous map is small; the one being written is large enough that a kill lands mid-write.
  const std::string path = Path("map.lmap");
  IdGenerator small_ids(99);
  testing::SyntheticMapOptions small_options;
  small_options.vertices_per_mission = 5;
  const Map previous = testing::BuildSyntheticMap(small_options, &small_ids).map;
  ASSERT_TRUE(SaveMap(previous, path).ok());

  testing::SyntheticMapOptions big_options;
  big_options.vertices_per_mission = 400;
  big_options.landmarks_per_m = 40.0;
  big_options.num_cameras = 2;
  const Map big = testing::BuildSyntheticMap(big_options, &ids_).map;
  for (const int delay_us : {0, 300, 1000, 3000, 10000}) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      while (true) {
        if (!SaveMap(big, path).ok()) _exit(3);
      }
    }
    usleep(delay_us);
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    const auto loaded = LoadMap(path);
    ASSERT_TRUE(loaded.ok()) << "after a kill at " << delay_us << " us: " << loaded.status().ToString();
    EXPECT_TRUE(loaded->num_vertices() == previous.num_vertices() ||
                loaded->num_vertices() == big.num_vertices());
    ASSERT_TRUE(SaveMap(previous, path).ok());
  }
  // A killed writer leaves its temporary file behind, never a damaged target, and the next save
  // of the same file removes it.
  EXPECT_EQ(LoadMap(path).value().num_vertices(), previous.num_vertices());
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace longmap::map
