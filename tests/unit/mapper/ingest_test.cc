// longmap ingest on a short simulated session made here with shared/sim: a small city, a walk of
// a few seconds (standing, then under way), the sim rig at half resolution (376x240) so that the
// session renders in seconds. The map it gives is checked against the session's truth: ATE of the
// vertices against the ground truth, ground truth on every vertex, landmarks near their
// observations with consistent backlinks, IMU edges that cover every raw sample.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "mapper/ingest/ingest.h"
#include "shared/core/resource_usage.h"
#include "shared/core/yaml_options.h"
#include "shared/io/asl_dataset.h"
#include "shared/map/consistency.h"
#include "shared/sim/city.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/route.h"
#include "shared/sim/session.h"
#include "shared/sim/sim_rig.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::ingest {
namespace {

constexpr double kDurationS = 5.0;
constexpr core::TimeNs kT0Ns = 1'000'000'000'000;

IngestOptions TestOptions() {
  IngestOptions options;
  options.id_seed = 42;
  // A quarter of the pixels: a budget that keeps maplab's feature density.
  options.vio.frontend.tracker.detector.max_features = 300;
  options.vio.frontend.tracker.detector.border_px = 13;
  return options;
}

class IngestTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("longmap_ingest_test_" + std::to_string(::getpid())));
    sim::CityOptions city_options;
    city_options.streets_x = 2;
    city_options.streets_y = 2;
    core::Expected<sim::City> city = sim::BuildCity(city_options, 5);
    ASSERT_TRUE(city.ok()) << city.status().ToString();
    city_ = new sim::City(std::move(city).value());
    sim::WalkOptions walk_options;
    walk_options.still_s = 1.0;
    walk_options.ramp_s = 1.5;
    const sim::Route route =
        sim::PlanRoute(*city_, 0, sim::RouteMode::kOwn,
                       sim::WalkTrajectory::RequiredRouteLength(kDurationS, walk_options), 1.2, 5);
    core::Expected<sim::WalkTrajectory> walk =
        sim::WalkTrajectory::Create(route.polyline, kDurationS, walk_options, 5);
    ASSERT_TRUE(walk.ok()) << walk.status().ToString();
    rig_ = new sensors::Rig(sim::HalfResolutionSimRig(true));
    const sim::SessionRenderer renderer(&city_->world, *rig_, sim::RenderOptions{});
    sim::SessionInput input;
    input.trajectory = &*walk;
    input.t0_ns = kT0Ns;
    sim::ImuData imu = sim::SynthesizeImu(*walk, rig_->imu, kT0Ns, sim::ImuSynthOptions{}, 5);
    input.imu = std::move(imu.samples);
    input.ground_truth = sim::ToGroundTruthTrajectory(imu.ground_truth);
    input.appearance = sim::Appearance::FromChange(0.0, 5);
    input.noise_seed = 5;
    const auto written = renderer.Write(dir_->string(), input, sim::SessionOptions{});
    ASSERT_TRUE(written.ok()) << written.status().ToString();
    distance_m_ = written->distance_m;

    core::Expected<io::AslDataset> dataset = io::AslDataset::Open(dir_->string());
    ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
    dataset_ = new io::AslDataset(std::move(dataset).value());
    core::Expected<IngestResult> result = IngestDataset(*dataset_, *rig_, TestOptions(), "test");
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    result_ = new IngestResult(std::move(result).value());
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dataset_;
    delete rig_;
    delete city_;
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }

  static std::filesystem::path* dir_;
  static sim::City* city_;
  static sensors::Rig* rig_;
  static io::AslDataset* dataset_;
  static IngestResult* result_;
  static double distance_m_;
};

std::filesystem::path* IngestTest::dir_ = nullptr;
sim::City* IngestTest::city_ = nullptr;
sensors::Rig* IngestTest::rig_ = nullptr;
io::AslDataset* IngestTest::dataset_ = nullptr;
IngestResult* IngestTest::result_ = nullptr;
double IngestTest::distance_m_ = 0.0;

TEST_F(IngestTest, TracksTheWholeSessionInOneSegmentWithinTheAccuracyTarget) {
  const IngestResult& r = *result_;
  if (r.accuracy) {
    std::printf("ingest: %lld frames, %zu vertices, %zu landmarks (%lld good), ATE %.4f m over "
                "%.2f m (%.3f %%)\n",
                static_cast<long long>(r.frames), r.map.num_vertices(), r.map.num_landmarks(),
                static_cast<long long>(r.landmarks.good), r.accuracy->ate_rmse_m,
                r.accuracy->ground_truth_distance_m, r.accuracy->ate_percent);
  }
  ASSERT_EQ(r.frames, static_cast<int64_t>(dataset_->frames(0).size()));
  EXPECT_EQ(r.frames_lost, 0);
  EXPECT_EQ(r.num_resets, 0);
  EXPECT_EQ(r.segment_starts.size(), 1u);
  // Static initialization needs static_window_s = 0.5 s of stillness: the rest of the second
  // of standing is tracked.
  const double max_untracked_frames = /*still_s=*/1.0 * /*rate_hz=*/20.0;
  EXPECT_LE(r.frames_no_state, max_untracked_frames);
  EXPECT_EQ(static_cast<int64_t>(r.map.num_vertices()), r.frames - r.frames_no_state);
  ASSERT_TRUE(r.accuracy.has_value());
  EXPECT_EQ(r.accuracy->num_poses, static_cast<int64_t>(r.map.num_vertices()));
  // The session's own path (renderer's ground truth) against the vertices' share of it.
  EXPECT_GT(r.accuracy->ground_truth_distance_m, 0.5 * distance_m_);
  EXPECT_LE(r.accuracy->ground_truth_distance_m, distance_m_ + 1e-6);
  const double max_ate_percent = 1.0;  // at 376x240 and over 3 m: looser than the 0.3 % target
  EXPECT_LT(r.accuracy->ate_percent, max_ate_percent)
      << "ATE " << r.accuracy->ate_rmse_m << " m over " << r.accuracy->ground_truth_distance_m;
  EXPECT_NEAR(r.distance_m, r.accuracy->ground_truth_distance_m,
              0.05 * r.accuracy->ground_truth_distance_m);
}

TEST_F(IngestTest, MapIsConsistentAndEveryVertexCarriesStateKeypointsAndGroundTruth) {
  const map::Map& map = result_->map;
  ASSERT_TRUE(map::CheckConsistency(map).ok()) << map::CheckConsistency(map).ToString();
  ASSERT_EQ(map.num_missions(), 1u);
  const map::Mission& mission = map.mission(result_->mission_id);
  EXPECT_EQ(mission.name, "test");
  ASSERT_EQ(mission.rig.cameras.size(), 2u);
  const io::Trajectory& gt = *dataset_->ground_truth();
  for (const map::VertexId& id : map.MissionVertices(result_->mission_id)) {
    const map::Vertex& v = map.vertex(id);
    ASSERT_EQ(v.frames.size(), 2u);
    EXPECT_GT(v.frames[0].size(), 100u);  // of a 300 budget; BRISK drops only border points
    EXPECT_GT(v.frames[1].size(), 50u);   // stereo matches
    for (const map::VisualFrame& f : v.frames) {
      ASSERT_EQ(f.descriptors.size(), f.size() * map::kDescriptorBytes);
      for (size_t k = 0; k < f.size(); ++k) EXPECT_GT(f.track_ids[k], 0);
    }
    // The sim writes ground truth at every IMU sample and frames fall on IMU samples.
    ASSERT_TRUE(v.T_W_I_ground_truth.has_value());
    const auto it = std::find_if(gt.poses.begin(), gt.poses.end(),
                                 [&](const io::StampedPose& p) { return p.t_ns == v.t_ns; });
    ASSERT_NE(it, gt.poses.end());
    EXPECT_LT((it->T_W_B.t() - v.T_W_I_ground_truth->t()).norm(), 1e-9);
    // Biases near the simulator's (ImuSynthOptions: sigma 0.003 rad/s, 0.05 m/s^2 per axis).
    EXPECT_LT(v.gyro_bias.norm(), 0.02);
  }
}

TEST_F(IngestTest, ImuEdgesJoinConsecutiveVerticesAndCoverEverySample) {
  const map::Map& map = result_->map;
  const std::vector<map::VertexId>& vertices = map.MissionVertices(result_->mission_id);
  ASSERT_GE(vertices.size(), 2u);
  EXPECT_EQ(map.num_edges(), vertices.size() - 1);
  std::set<core::TimeNs> covered;
  for (size_t k = 0; k + 1 < vertices.size(); ++k) {
    const map::EdgeId e = map.FindEdge(vertices[k], vertices[k + 1], map::EdgeType::kImu);
    ASSERT_TRUE(e.valid()) << "no IMU edge after vertex " << k;
    const auto& samples = std::get<map::ImuEdge>(map.edge(e).data).samples;
    ASSERT_FALSE(samples.empty());
    EXPECT_EQ(samples.front().t_ns, map.vertex(vertices[k]).t_ns);
    EXPECT_EQ(samples.back().t_ns, map.vertex(vertices[k + 1]).t_ns);
    for (const auto& s : samples) covered.insert(s.t_ns);
  }
  const core::TimeNs t_first = map.vertex(vertices.front()).t_ns;
  const core::TimeNs t_last = map.vertex(vertices.back()).t_ns;
  size_t expected = 0;
  for (const auto& s : dataset_->imu()) expected += s.t_ns >= t_first && s.t_ns <= t_last;
  EXPECT_EQ(covered.size(), expected);
}

TEST_F(IngestTest, LandmarksReprojectOntoTheirObservationsWithBacklinks) {
  const map::Map& map = result_->map;
  const TrackLandmarkStats& s = result_->landmarks;
  EXPECT_EQ(s.landmarks, static_cast<int64_t>(map.num_landmarks()));
  EXPECT_GT(map.num_landmarks(), 500u);
  EXPECT_GT(s.good, s.landmarks / 4);
  EXPECT_LT(s.mean_reprojection_error_px, 1.0);
  const double max_reprojection_error_px = TestOptions().landmarks.max_reprojection_error_px;
  size_t observations = 0;
  for (const auto& [id, l] : map.landmarks()) {
    std::set<map::VertexId> vertices;
    for (const map::Observation& o : l.observations) {
      const map::Vertex& v = map.vertex(o.vertex_id);
      // The backlink's keypoint links forward to this landmark.
      ASSERT_EQ(v.frames[o.camera_index].landmark_ids[o.keypoint_index], id);
      const core::SE3 T_C_G = map.T_G_C(o.vertex_id, o.camera_index).Inverse();
      Eigen::Vector2d uv;
      ASSERT_TRUE(map.mission(l.mission_id)
                      .rig.cameras[o.camera_index]
                      .camera.Project(T_C_G * map.LandmarkPositionInGlobal(id), &uv));
      EXPECT_LE((uv - v.frames[o.camera_index].keypoints[o.keypoint_index].uv_px).norm(),
                max_reprojection_error_px + 1e-9);
      vertices.insert(o.vertex_id);
    }
    EXPECT_GE(vertices.size(), 2u);
    observations += l.observations.size();
    // One track, one landmark: all its keypoints carry the same track id.
    std::set<int64_t> track_ids;
    for (const map::Observation& o : l.observations) {
      track_ids.insert(map.vertex(o.vertex_id).frames[o.camera_index].track_ids[o.keypoint_index]);
    }
    EXPECT_EQ(track_ids.size(), 1u);
  }
  EXPECT_EQ(observations, map.num_observations());
}

TEST_F(IngestTest, GoodLandmarksLieOnTheSimulatedSurfaces) {
  // Truth: the range along the first observation's ray to the first surface of the simulated
  // world, cast from that vertex's ground-truth camera pose. Estimate: the landmark's range from
  // the same camera at the VIO pose. Ranges, unlike positions, need no alignment.
  const map::Map& map = result_->map;
  std::vector<double> relative_errors;
  for (const auto& [id, l] : map.landmarks()) {
    if (l.quality != map::LandmarkQuality::kGood) continue;
    const map::Observation& o = l.observations.front();
    const map::Vertex& v = map.vertex(o.vertex_id);
    const sensors::RigCamera& camera = rig_->cameras[o.camera_index];
    Eigen::Vector3d bearing_C;
    ASSERT_TRUE(camera.camera.Unproject(v.frames[o.camera_index].keypoints[o.keypoint_index].uv_px,
                                        &bearing_C));
    const core::SE3 T_W_C = *v.T_W_I_ground_truth * camera.T_I_C;
    const Eigen::Vector3f origin = T_W_C.t().cast<float>();
    const Eigen::Vector3f direction = (T_W_C.q() * bearing_C.normalized()).cast<float>();
    const sim::RayHit hit = city_->world.Intersect(origin.data(), direction.data(), 0.05f, 500.0f);
    if (hit.object == sim::RayHit::kSky) continue;
    const double range_est_m = (map.T_G_C(o.vertex_id, o.camera_index).Inverse() * l.p_M).norm();
    relative_errors.push_back(std::abs(range_est_m - hit.t) / hit.t);
  }
  ASSERT_GT(relative_errors.size(), 100u);
  std::printf("landmark range error against the simulated surfaces: median %.4f, p90 %.4f (%zu)\n",
              core::Percentile(relative_errors, 0.5), core::Percentile(relative_errors, 0.9),
              relative_errors.size());
  const double max_median_relative_error = 0.04;
  const double max_p90_relative_error = 0.15;  // corners and depth edges: the ray grazes
  EXPECT_LT(core::Percentile(relative_errors, 0.5), max_median_relative_error);
  EXPECT_LT(core::Percentile(relative_errors, 0.9), max_p90_relative_error);
}

TEST(IngestOptionsTest, UnknownKeyInTheYamlIsAnErrorNamingFileLineAndKey) {
  core::Expected<YAML::Node> node = core::LoadYamlString(
      "id_seed: 1\nvio:\n  frontend:\n    detector: {max_featurez: 10}\n", "ingest.yaml");
  ASSERT_TRUE(node.ok());
  core::YamlOptionsReader reader(*node, "ingest.yaml");
  IngestOptions options;
  const core::Status status = ReadIngestOptions(&reader, &options);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("ingest.yaml:4"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("vio.frontend.detector.max_featurez"), std::string::npos)
      << status.message();
}

TEST(IngestOptionsTest, ValuesAreReadAndInvalidOnesRejected) {
  core::Expected<YAML::Node> node = core::LoadYamlString(
      "id_seed: 9\n"
      "vio: {use_stereo: false, frontend: {detector: {max_features: 123}},\n"
      "      estimator: {max_keyframes: 9}}\n"
      "landmarks: {min_vertices: 3}\n",
      "ingest.yaml");
  ASSERT_TRUE(node.ok());
  core::YamlOptionsReader reader(*node, "ingest.yaml");
  IngestOptions options;
  const core::Status status = ReadIngestOptions(&reader, &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_FALSE(options.vio.use_stereo);
  EXPECT_EQ(options.id_seed, 9u);
  EXPECT_EQ(options.vio.frontend.tracker.detector.max_features, 123);
  EXPECT_EQ(options.vio.estimator.max_keyframes, 9);
  // Ingest's default: no state covariance (the map keeps none), unless the yaml asks for it.
  EXPECT_FALSE(options.vio.estimator.compute_covariance);
  EXPECT_EQ(options.landmarks.min_vertices, 3);

  IngestOptions bad;
  bad.landmarks.max_reprojection_error_px = 0.0;
  EXPECT_EQ(bad.Validate().message(),
            "IngestOptions.landmarks: TrackLandmarkOptions: field 'max_reprojection_error_px': "
            "expected > 0 px, got 0");
}

TEST(IngestOptionsTest, DefaultConfigFileHoldsTheDefaults) {
  core::Expected<IngestOptions> loaded =
      LoadIngestOptions(std::string(LONGMAP_SOURCE_DIR) + "/config/mapper/ingest.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const IngestOptions defaults;
  EXPECT_EQ(loaded->vio.use_stereo, defaults.vio.use_stereo);
  EXPECT_EQ(loaded->vio.frontend.tracker.detector.max_features,
            defaults.vio.frontend.tracker.detector.max_features);
  EXPECT_EQ(loaded->vio.estimator.max_keyframes, defaults.vio.estimator.max_keyframes);
  EXPECT_EQ(loaded->vio.estimator.keyframes.min_parallax_px,
            defaults.vio.estimator.keyframes.min_parallax_px);
  EXPECT_EQ(loaded->vio.estimator.compute_covariance, defaults.vio.estimator.compute_covariance);
  EXPECT_EQ(loaded->landmarks.quality.min_observers, defaults.landmarks.quality.min_observers);
  EXPECT_EQ(loaded->landmarks.max_reprojection_error_px,
            defaults.landmarks.max_reprojection_error_px);
}

TEST(TrackCollectorTest, ATrackThatLivesThroughAResetBecomesTwoCandidates) {
  TrackCollector c;
  const map::VertexId a(1, 1), b(1, 2), d(1, 3);
  c.Add(0, 7, {a, 0, 0});
  c.Add(0, 8, {a, 0, 1});
  c.Add(0, 7, {b, 0, 3});
  c.Add(1, 7, {d, 0, 2});  // after a reset
  ASSERT_EQ(c.tracks().size(), 3u);
  EXPECT_EQ(c.tracks()[0], (std::vector<map::Observation>{{a, 0, 0}, {b, 0, 3}}));
  EXPECT_EQ(c.tracks()[1], (std::vector<map::Observation>{{a, 0, 1}}));
  EXPECT_EQ(c.tracks()[2], (std::vector<map::Observation>{{d, 0, 2}}));
}

TEST(PercentileTest, NearestRank) {
  EXPECT_EQ(core::Percentile({}, 0.5), 0.0);
  EXPECT_EQ(core::Percentile({5.0, 1.0, 3.0}, 0.5), 3.0);
  EXPECT_EQ(core::Percentile({5.0, 1.0, 3.0}, 1.0), 5.0);
  EXPECT_EQ(core::Percentile({5.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
}

}  // namespace
}  // namespace longmap::ingest
