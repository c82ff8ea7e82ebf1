#include "tests/unit/map/synthetic_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "shared/core/check.h"
#include "shared/core/so3.h"

namespace longmap::testing {
namespace {

// Camera looking along +y of the body: x_C = x_I, y_C = -z_I, z_C = y_I.
Eigen::Matrix3d R_I_C_SideLooking() {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(0, 1, 0);
  return R;
}

}  // namespace

sensors::Rig MakeTestRig(int num_cameras) {
  LONGMAP_CHECK(num_cameras == 1 || num_cameras == 2, "1 or 2 cameras");
  sensors::Rig rig;
  rig.label = "test_rig";
  for (int c = 0; c < num_cameras; ++c) {
    auto camera = sensors::Camera::Create(
        sensors::CameraModelType::kPinholeRadtan, 752, 480,
        {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
    LONGMAP_CHECK(camera.ok(), camera.status().ToString());
    rig.cameras.push_back(sensors::RigCamera{"cam" + std::to_string(c), std::move(camera).value(),
                                             core::SE3(R_I_C_SideLooking(), Eigen::Vector3d(-0.11 * c, 0.02, 0.0)),
                                             20.0});
  }
  return rig;
}

core::SE3 CorridorPose(int index, double spacing_m) {
  const double x = index * spacing_m;
  const Eigen::Vector3d t(x, 0.1 * std::sin(0.3 * x), 0.05 * std::sin(0.5 * x));
  const Eigen::Vector3d rpy(0.02 * std::sin(0.7 * x), 0.02 * std::cos(0.4 * x), 0.1 * std::sin(0.2 * x));
  const Eigen::Quaterniond q = Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
  return core::SE3(q, t);
}

SyntheticMap BuildSyntheticMap(const SyntheticMapOptions& options, map::IdGenerator* ids) {
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto random_byte = [&rng]() { return static_cast<uint8_t>(rng() & 0xff); };

  SyntheticMap result;
  map::Map& map = result.map;
  int64_t next_track = 0;
  for (int mission_index = 0; mission_index < options.num_missions; ++mission_index) {
    map::Mission mission;
    mission.id = ids->Next<map::MissionId>();
    mission.name = "synthetic_" + std::to_string(mission_index);
    mission.rig = MakeTestRig(options.num_cameras);
    mission.base_frame_known = mission_index == 0;
    mission.T_G_M = core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, 0.3 * mission_index)),
                              Eigen::Vector3d(2.0 * mission_index, -1.0 * mission_index, 0));
    mission.T_G_M_covariance = core::Matrix6d::Identity() * (mission_index == 0 ? 0.0 : 1.0);
    const sensors::Rig rig = mission.rig;
    const map::MissionId mission_id = mission.id;
    LONGMAP_CHECK(map.AddMission(std::move(mission)).ok(), "AddMission");

    // Landmarks on the wall, sorted by x for the per-vertex window search.
    const double length_m = (options.vertices_per_mission - 1) * options.vertex_spacing_m;
    const double margin_m = 2.0 * options.wall_distance_m;
    const int num_landmarks =
        static_cast<int>(std::lround((length_m + 2 * margin_m) * options.landmarks_per_m));
    std::vector<Eigen::Vector3d> points(num_landmarks);
    for (Eigen::Vector3d& p : points) {
      p = {-margin_m + unit(rng) * (length_m + 2 * margin_m),
           options.wall_distance_m + (unit(rng) * 2.0 - 1.0), unit(rng) * 3.0 - 1.5};
    }
    std::sort(points.begin(), points.end(),
              [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.x() < b.x(); });
    std::vector<map::LandmarkId> landmark_ids(num_landmarks);
    std::vector<std::array<uint8_t, map::kDescriptorBytes>> base_descriptors(num_landmarks);
    std::vector<int64_t> track_ids(num_landmarks);
    for (int i = 0; i < num_landmarks; ++i) {
      map::Landmark l;
      l.id = landmark_ids[i] = ids->Next<map::LandmarkId>();
      l.mission_id = mission_id;
      l.p_M = points[i] + options.landmark_position_noise_m *
                              Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      result.true_p_M[l.id] = points[i];
      for (uint8_t& b : base_descriptors[i]) b = random_byte();
      track_ids[i] = next_track++;
      LONGMAP_CHECK(map.AddLandmark(std::move(l)).ok(), "AddLandmark");
    }

    const core::TimeNs t0_ns = 1'400'000'000'000'000'000LL + mission_index * 1'000'000'000'000LL;
    const core::TimeNs period_ns = core::SecondsToNs(options.vertex_period_s);
    map::VertexId previous;
    core::SE3 previous_T_M_I;
    for (int i = 0; i < options.vertices_per_mission; ++i) {
      map::Vertex v;
      v.id = ids->Next<map::VertexId>();
      v.mission_id = mission_id;
      v.t_ns = t0_ns + i * period_ns;
      v.T_M_I = CorridorPose(i, options.vertex_spacing_m);
      v.v_M = Eigen::Vector3d(options.vertex_spacing_m / options.vertex_period_s, 0, 0);
      v.accel_bias = Eigen::Vector3d(0.01, -0.02, 0.03);
      v.gyro_bias = Eigen::Vector3d(1e-3, 2e-3, -1e-3);
      if (options.ground_truth) v.T_W_I_ground_truth = mission_index == 0 ? v.T_M_I : core::SE3();
      const double x = v.T_M_I.t().x();
      const double window_m = 1.5 * (options.wall_distance_m + 1.0) + 0.2;
      const auto begin = std::lower_bound(points.begin(), points.end(), x - window_m,
                                          [](const Eigen::Vector3d& p, double value) { return p.x() < value; });
      const auto end = std::upper_bound(points.begin(), points.end(), x + window_m,
                                        [](double value, const Eigen::Vector3d& p) { return value < p.x(); });
      for (size_t c = 0; c < rig.cameras.size(); ++c) {
        const sensors::Camera& camera = rig.cameras[c].camera;
        const core::SE3 T_C_M = (v.T_M_I * rig.cameras[c].T_I_C).Inverse();
        map::VisualFrame frame;
        for (auto it = begin; it != end; ++it) {
          const int index = static_cast<int>(it - points.begin());
          const Eigen::Vector3d p_C = T_C_M * *it;
          Eigen::Vector2d uv;
          if (p_C.z() < 0.1 || !camera.Project(p_C, &uv) || !camera.IsInImage(uv, 1.0)) continue;
          map::Keypoint kp;
          kp.uv_px = uv + options.pixel_noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
          kp.scale_px = 8.0 + 20.0 * unit(rng);
          kp.orientation_rad = unit(rng) * 6.283185307179586;
          kp.uncertainty_px = options.pixel_noise_px > 0.0 ? options.pixel_noise_px : 1.0;
          std::array<uint8_t, map::kDescriptorBytes> descriptor = base_descriptors[index];
          for (int flip = 0; flip < 8; ++flip) descriptor[rng() % map::kDescriptorBytes] ^= uint8_t{1} << (rng() % 8);
          frame.AddKeypoint(kp, descriptor.data(), track_ids[index]);
          frame.landmark_ids.back() = landmark_ids[index];
        }
        const int clutter = static_cast<int>(options.clutter_fraction * frame.size());
        for (int k = 0; k < clutter; ++k) {
          map::Keypoint kp;
          kp.uv_px = {unit(rng) * 751.0, unit(rng) * 479.0};
          kp.scale_px = 8.0;
          std::array<uint8_t, map::kDescriptorBytes> descriptor;
          for (uint8_t& b : descriptor) b = random_byte();
          frame.AddKeypoint(kp, descriptor.data());
        }
        v.frames.push_back(std::move(frame));
      }
      const map::VertexId id = v.id;
      const core::SE3 T_M_I = v.T_M_I;
      const core::TimeNs t_ns = v.t_ns;
      const core::Status added = map.AddVertex(std::move(v));
      LONGMAP_CHECK(added.ok(), added.ToString());
      if (previous.valid()) {
        map::ImuEdge imu;
        const core::TimeNs t_prev = t_ns - period_ns;
        const core::TimeNs dt_ns = core::SecondsToNs(1.0 / options.imu_rate_hz);
        for (core::TimeNs t = t_prev; t <= t_ns; t += dt_ns) {
          sensors::ImuSample s;
          s.t_ns = t;
          s.accel_mps2 = T_M_I.q().conjugate() * Eigen::Vector3d(0, 0, 9.81) +
                         0.01 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
          s.gyro_radps = 0.001 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
          imu.samples.push_back(s);
        }
        map::Edge edge{ids->Next<map::EdgeId>(), previous, id, std::move(imu)};
        LONGMAP_CHECK(map.AddEdge(std::move(edge)).ok(), "AddEdge imu");
        if (options.relative_pose_edges) {
          map::RelativePoseEdge rel;
          rel.T_A_B = previous_T_M_I.Inverse() * T_M_I;
          rel.covariance = core::Matrix6d::Identity() * 1e-4;
          map::Edge rel_edge{ids->Next<map::EdgeId>(), previous, id, rel};
          LONGMAP_CHECK(map.AddEdge(std::move(rel_edge)).ok(), "AddEdge relative pose");
        }
      }
      previous = id;
      previous_T_M_I = T_M_I;
    }
    // Landmarks no camera saw (at the corridor's ends) carry no information: drop them.
    for (const map::LandmarkId& id : landmark_ids) {
      if (map.landmark(id).observations.empty()) {
        LONGMAP_CHECK(map.RemoveLandmark(id).ok(), "RemoveLandmark");
        result.true_p_M.erase(id);
      }
    }
  }
  return result;
}

}  // namespace longmap::testing
