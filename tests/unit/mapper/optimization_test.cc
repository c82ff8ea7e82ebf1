// Full-batch VI optimization on small synthetic maps with known truth
// (mapper/synthetic/synthetic_vi_map.h): the generator itself agrees with the truth, a perturbed
// map returns to the truth within the noise, the gauge vertex does not move, planted outliers are
// rejected, free base frames are recovered, and bad input is refused with its message.

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/optimization/gauge_manifold.h"
#include "mapper/synthetic/synthetic_vi_map.h"
#include "mapper/optimization/visual_inertial_optimizer.h"
#include "shared/core/so3.h"
#include "shared/map/consistency.h"
#include "shared/vio/imu_preintegration.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::optimization {
namespace {

synthetic::SyntheticViMapOptions SmallMap(int missions) {
  synthetic::SyntheticViMapOptions o;
  o.num_missions = missions;
  o.keyframes = 60 * missions;
  o.landmarks = 1500;
  o.observations = 120 * o.keyframes;  // ~120 per keyframe
  o.keyframe_spacing_m = 0.5;
  o.pixel_noise_px = 0.5;
  o.seed = 7;
  return o;
}

synthetic::SyntheticViMapOptions Perturbed(synthetic::SyntheticViMapOptions o) {
  o.position_noise_m = 0.1;
  o.rotation_noise_rad = 0.02;
  o.velocity_noise_mps = 0.1;
  o.landmark_noise_m = 0.1;
  o.zero_biases = true;
  return o;
}

struct Errors {
  double position_rms_m = 0.0;
  double rotation_max_rad = 0.0;
  double velocity_rms_mps = 0.0;
  double accel_bias_rms_mps2 = 0.0;
  double gyro_bias_rms_radps = 0.0;
  double landmark_median_m = 0.0;
};

Errors ErrorsAgainstTruth(const synthetic::SyntheticViMap& s) {
  Errors e;
  double p2 = 0.0, v2 = 0.0, ba2 = 0.0, bg2 = 0.0;
  for (const auto& [id, truth] : s.true_states) {
    const map::Vertex& v = s.map.vertex(id);
    p2 += (v.T_M_I.t() - truth.T_M_I.t()).squaredNorm();
    e.rotation_max_rad = std::max(e.rotation_max_rad, core::RotationDistance(v.T_M_I, truth.T_M_I));
    v2 += (v.v_M - truth.v_M).squaredNorm();
    ba2 += (v.accel_bias - truth.accel_bias).squaredNorm();
    bg2 += (v.gyro_bias - truth.gyro_bias).squaredNorm();
  }
  const double n = static_cast<double>(s.true_states.size());
  e.position_rms_m = std::sqrt(p2 / n);
  e.velocity_rms_mps = std::sqrt(v2 / n);
  e.accel_bias_rms_mps2 = std::sqrt(ba2 / n);
  e.gyro_bias_rms_radps = std::sqrt(bg2 / n);
  std::vector<double> d;
  for (const auto& [id, p] : s.true_p_M) {
    if (s.map.HasLandmark(id) && s.map.landmark(id).quality == map::LandmarkQuality::kGood) {
      d.push_back((s.map.landmark(id).p_M - p).norm());
    }
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  e.landmark_median_m = d[d.size() / 2];
  return e;
}

VisualInertialOptions TestOptions() {
  VisualInertialOptions o;
  o.max_iterations = 40;
  o.iterations_per_round = 20;
  o.num_threads = 2;
  return o;
}

TEST(SyntheticViMap, AgreesWithItsTruth) {
  map::IdGenerator ids(1);
  synthetic::SyntheticViMapOptions options = SmallMap(2);
  options.pixel_noise_px = 0.0;
  options.imu_noise = false;
  const synthetic::SyntheticViMap s = synthetic::BuildSyntheticViMap(options, &ids).value();
  ASSERT_TRUE(map::CheckConsistency(s.map).ok());
  EXPECT_EQ(s.map.num_vertices(), 120u);
  // ~120 observations per keyframe, as asked (the ones of dropped landmarks aside).
  const double per_keyframe = static_cast<double>(s.map.num_observations()) / s.map.num_vertices();
  EXPECT_GT(per_keyframe, 100.0);
  EXPECT_LE(per_keyframe, 121.0);
  // Noise-free keypoints are the exact projections of the true landmarks from the true poses.
  double max_error_px = 0.0;
  for (const auto& [id, landmark] : s.map.landmarks()) {
    for (const map::Observation& o : landmark.observations) {
      const map::Vertex& v = s.map.vertex(o.vertex_id);
      const map::Mission& vm = s.map.mission(v.mission_id);
      const core::SE3 T_G_C =
          vm.T_G_M * s.true_states.at(o.vertex_id).T_M_I * vm.rig.cameras[0].T_I_C;
      const Eigen::Vector3d p_G = s.map.mission(landmark.mission_id).T_G_M * s.true_p_M.at(id);
      Eigen::Vector2d uv;
      ASSERT_TRUE(vm.rig.cameras[0].camera.Project(T_G_C.Inverse() * p_G, &uv));
      max_error_px =
          std::max(max_error_px, (uv - v.frames[0].keypoints[o.keypoint_index].uv_px).norm());
    }
  }
  EXPECT_LT(max_error_px, 1e-6);
  // Noise-free IMU samples preintegrate to the true relative motion: the discretization error of
  // holding each 200 Hz sample is far below one sigma of the EuRoC noise model.
  double max_whitened = 0.0;
  for (const auto& [eid, edge] : s.map.edges()) {
    const auto& imu = std::get<map::ImuEdge>(edge.data);
    const vio::NavState& i = s.true_states.at(edge.from);
    const vio::NavState& j = s.true_states.at(edge.to);
    vio::ImuPreintegration pre(i.gyro_bias, i.accel_bias, sensors::ImuNoise{});
    pre.IntegrateRange(imu.samples, s.map.vertex(edge.from).t_ns, s.map.vertex(edge.to).t_ns);
    const vio::Vector15d r = pre.Residual(i, j, Eigen::Vector3d(0, 0, -9.81));
    max_whitened = std::max(max_whitened, std::sqrt(r.dot(pre.Information() * r)));
  }
  EXPECT_LT(max_whitened, 0.5);
}

// The estimate the data supports, found from the truth itself: its error is the noise floor.
// From a perturbed start the optimizer must reach the same minimum.
TEST(OptimizeVisualInertial, ReachesTheTruthsOptimumFromAPerturbedMapWithTheGaugeVertexFixed) {
  map::IdGenerator truth_ids(2), perturbed_ids(2);  // same ids, same truth, same noise draws
  synthetic::SyntheticViMap reference = synthetic::BuildSyntheticViMap(SmallMap(2), &truth_ids).value();
  synthetic::SyntheticViMap s = synthetic::BuildSyntheticViMap(Perturbed(SmallMap(2)), &perturbed_ids).value();
  // Tilt the gauge vertex: roll and pitch are observable (gravity) and must come back; its
  // position and yaw are the gauge and must not move at all.
  const map::VertexId first = s.map.MissionVertices(s.map.mission_ids()[0]).front();
  map::Vertex& v0 = s.map.MutableVertex(first);
  const Eigen::Vector3d rpy = RollPitchYaw(v0.T_M_I.R());
  v0.T_M_I = core::SE3(Eigen::Matrix3d(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(rpy.y() + 0.02, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(rpy.x() - 0.02, Eigen::Vector3d::UnitX())),
                       v0.T_M_I.t());
  const core::SE3 first_before = v0.T_M_I;
  const Errors before = ErrorsAgainstTruth(s);
  ASSERT_GT(before.position_rms_m, 0.1);

  ASSERT_TRUE(OptimizeVisualInertial(&reference.map, TestOptions()).ok());
  const OptimizationReport report = OptimizeVisualInertial(&s.map, TestOptions()).value();
  EXPECT_TRUE(map::CheckConsistency(s.map).ok());
  EXPECT_EQ(report.missions, 2);
  EXPECT_GT(report.cross_mission_terms, 0);  // the missions share landmarks
  EXPECT_EQ(report.imu_terms, 118);
  EXPECT_LT(report.final_cost, 1e-3 * report.initial_cost);
  EXPECT_GE(report.history.size(), 2u);
  // Inliers with 0.5 px noise are not rejected at 10 px; the residual is the keypoint noise
  // (mean |n| = sigma sqrt(pi / 2) = 0.63 px for 2D Gaussian noise of sigma 0.5 px).
  EXPECT_EQ(report.rejected_observations, 0);
  EXPECT_NEAR(report.mean_reprojection_error_px, 0.63, 0.1);

  // The gauge: position bit-for-bit and yaw to round-off; roll and pitch back to the optimum.
  const core::SE3& first_after = s.map.vertex(first).T_M_I;
  EXPECT_EQ(first_after.t(), first_before.t());
  EXPECT_NEAR(core::YawOf(first_after.R()), core::YawOf(first_before.R()), 1e-12);
  EXPECT_TRUE(testing::PosesNear(first_after, reference.map.vertex(first).T_M_I, 0.0, 1e-4));

  // Same minimum as from the truth.
  constexpr double kSameOptimumM = 1e-3;
  constexpr double kSameLandmarkM = 5e-3;  // far points: a flat valley along their depth
  constexpr double kSameOptimumRad = 1e-4;
  for (const auto& [id, truth] : s.true_states) {
    EXPECT_TRUE(testing::PosesNear(s.map.vertex(id).T_M_I, reference.map.vertex(id).T_M_I,
                                   kSameOptimumM, kSameOptimumRad));
  }
  int compared = 0;
  for (const auto& [id, landmark] : s.map.landmarks()) {
    const map::Landmark& r = reference.map.landmark(id);
    if (landmark.quality != map::LandmarkQuality::kGood || r.quality != map::LandmarkQuality::kGood)
      continue;
    EXPECT_LT((landmark.p_M - r.p_M).norm(), kSameLandmarkM) << id.Hex();
    ++compared;
  }
  EXPECT_GT(compared, 1000);

  // And that optimum is the truth within the noise: named tolerances for 0.5 px keypoints and the
  // EuRoC IMU over a 30 m lap (the gauge is held at the first vertex, so drift accumulates).
  const Errors after = ErrorsAgainstTruth(s);
  constexpr double kMaxPositionRmsM = 0.03;
  constexpr double kMaxRotationRad = 0.002;
  constexpr double kMaxVelocityRmsMps = 0.01;
  constexpr double kMaxAccelBiasRmsMps2 = 0.01;
  constexpr double kMaxGyroBiasRmsRadps = 2e-4;
  constexpr double kMaxLandmarkMedianM = 0.05;
  EXPECT_LT(after.position_rms_m, kMaxPositionRmsM) << before.position_rms_m;
  EXPECT_LT(after.rotation_max_rad, kMaxRotationRad) << before.rotation_max_rad;
  EXPECT_LT(after.velocity_rms_mps, kMaxVelocityRmsMps) << before.velocity_rms_mps;
  EXPECT_LT(after.accel_bias_rms_mps2, kMaxAccelBiasRmsMps2) << before.accel_bias_rms_mps2;
  EXPECT_LT(after.gyro_bias_rms_radps, kMaxGyroBiasRmsRadps) << before.gyro_bias_rms_radps;
  EXPECT_LT(after.landmark_median_m, kMaxLandmarkMedianM) << before.landmark_median_m;
}

TEST(OptimizeVisualInertial, RejectsPlantedOutliersAndUnlinksThem) {
  map::IdGenerator ids(3);
  synthetic::SyntheticViMap s = synthetic::BuildSyntheticViMap(Perturbed(SmallMap(1)), &ids).value();
  // Move 2% of the keypoints of good landmarks by 40 px: gross mismatches.
  std::mt19937 rng(5);
  std::set<std::pair<map::VertexId, int>> planted;
  for (const map::VertexId& id : s.map.MissionVertices(s.map.mission_ids()[0])) {
    map::VisualFrame& frame = s.map.MutableVertex(id).frames[0];
    for (size_t k = 0; k < frame.size(); ++k) {
      if (!frame.landmark_ids[k].valid() ||
          s.map.landmark(frame.landmark_ids[k]).quality != map::LandmarkQuality::kGood ||
          rng() % 50 != 0) {
        continue;
      }
      frame.keypoints[k].uv_px += Eigen::Vector2d(28.0, -28.0);
      planted.insert({id, static_cast<int>(k)});
    }
  }
  ASSERT_GT(planted.size(), 50u);
  const int64_t observations_before = static_cast<int64_t>(s.map.num_observations());
  const OptimizationReport report = OptimizeVisualInertial(&s.map, TestOptions()).value();
  EXPECT_TRUE(map::CheckConsistency(s.map).ok());
  for (const auto& [vertex, keypoint] : planted) {
    EXPECT_FALSE(s.map.vertex(vertex).frames[0].landmark_ids[keypoint].valid())
        << "planted outlier kept at keypoint " << keypoint;
  }
  // Only the planted ones go (a few inliers may follow a landmark that turned bad).
  EXPECT_GE(report.rejected_observations, static_cast<int64_t>(planted.size()));
  EXPECT_LE(report.rejected_observations, static_cast<int64_t>(planted.size()) + 20);
  EXPECT_EQ(static_cast<int64_t>(s.map.num_observations()),
            observations_before - report.rejected_observations);
  EXPECT_GE(report.rounds, 2);
  // With the robust loss and the outliers gone, the truth is still recovered to the noise floor.
  EXPECT_LT(ErrorsAgainstTruth(s).position_rms_m, 0.05);
}

TEST(OptimizeVisualInertial, OptimizedBaseFramesRecoverTheTrueAlignment) {
  map::IdGenerator ids(4);
  synthetic::SyntheticViMap s = synthetic::BuildSyntheticViMap(SmallMap(2), &ids).value();
  const map::MissionId m0 = s.map.mission_ids()[0], m1 = s.map.mission_ids()[1];
  const core::SE3 true_T_G_M1 = s.map.mission(m1).T_G_M;
  const core::SE3 T_G_M0 = s.map.mission(m0).T_G_M;
  // A misalignment of mission 1, as anchoring would leave it: 0.3 m and 2 deg of yaw.
  s.map.MutableMission(m1).T_G_M =
      true_T_G_M1 *
      core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, 0.035)), Eigen::Vector3d(0.3, -0.2, 0.1));
  VisualInertialOptions options = TestOptions();
  options.optimize_base_frames = true;
  const OptimizationReport report = OptimizeVisualInertial(&s.map, options).value();
  EXPECT_TRUE(testing::PosesNear(s.map.mission(m0).T_G_M, T_G_M0, 0.0, 0.0));  // the anchor
  // Within the noise floor of the trajectory itself (2-3 cm, see above).
  EXPECT_TRUE(testing::PosesNear(s.map.mission(m1).T_G_M, true_T_G_M1, 0.05, 0.003));
  EXPECT_LT(report.final_cost, 0.1 * report.initial_cost);  // down to the noise floor
  EXPECT_NE(report.gauge.find("1 other base frame(s) optimized"), std::string::npos)
      << report.gauge;
}

TEST(OptimizeVisualInertial, LeavesOutMissionsWithoutABaseFrameAndRefusesBadInput) {
  map::IdGenerator ids(5);
  synthetic::SyntheticViMap s = synthetic::BuildSyntheticViMap(SmallMap(2), &ids).value();
  const map::MissionId m1 = s.map.mission_ids()[1];
  s.map.MutableMission(m1).base_frame_known = false;
  const map::VertexId some = s.map.MissionVertices(m1)[5];
  const core::SE3 untouched = s.map.vertex(some).T_M_I;
  const OptimizationReport report = OptimizeVisualInertial(&s.map, TestOptions()).value();
  EXPECT_EQ(report.missions, 1);
  ASSERT_EQ(report.skipped_missions.size(), 1u);
  EXPECT_EQ(report.skipped_missions[0], m1.Hex() + ": base frame unknown");
  EXPECT_EQ(report.cross_mission_terms, 0);
  EXPECT_TRUE(testing::PosesNear(s.map.vertex(some).T_M_I, untouched, 0.0, 0.0));

  EXPECT_EQ(RobustLossFromName("tukey").status().message(),
            "expected cauchy, huber or none, got 'tukey'");
  EXPECT_EQ(LinearSolverFromName("dense_qr").status().message(),
            "expected auto, sparse_schur or iterative_schur, got 'dense_qr'");
  for (RobustLoss loss : {RobustLoss::kCauchy, RobustLoss::kHuber, RobustLoss::kNone}) {
    EXPECT_EQ(RobustLossFromName(RobustLossName(loss)).value(), loss);
  }
  for (LinearSolver solver :
       {LinearSolver::kAuto, LinearSolver::kSparseSchur, LinearSolver::kIterativeSchur}) {
    EXPECT_EQ(LinearSolverFromName(LinearSolverName(solver)).value(), solver);
  }
  VisualInertialOptions bad = TestOptions();
  bad.max_reprojection_error_px = 0.0;
  EXPECT_EQ(OptimizeVisualInertial(&s.map, bad).status().message(),
            "optimize option max_reprojection_error_px: expected > 0, got 0.000000");
  for (const auto& [id, landmark] : s.map.landmarks()) {
    s.map.MutableLandmark(id).quality = map::LandmarkQuality::kUnknown;
  }
  EXPECT_EQ(
      OptimizeVisualInertial(&s.map, TestOptions()).status().message(),
      "no good landmark observed twice in the missions to optimize (run filter-landmarks first?)");
}

}  // namespace
}  // namespace longmap::optimization
