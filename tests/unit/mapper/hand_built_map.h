#pragma once

// Tiny hand-built maps for the mapper's rule tests: one mission, vertices at given poses, each
// observing a chosen set of landmarks (one keypoint per landmark, at the landmark's true
// projection when it projects), joined by exact IMU and relative-pose edges.

#include <vector>

#include "shared/map/map.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::testing {

struct HandBuiltMap {
  map::Map map;
  map::MissionId mission;
  std::vector<map::VertexId> vertices;
  std::vector<map::LandmarkId> landmarks;
};

inline HandBuiltMap BuildHandMap(const std::vector<core::SE3>& poses,
                                 const std::vector<std::vector<int>>& observed,
                                 const std::vector<Eigen::Vector3d>& points, map::IdGenerator* ids) {
  HandBuiltMap h;
  map::Mission mission;
  mission.id = h.mission = ids->Next<map::MissionId>();
  mission.rig = MakeTestRig(1);
  LONGMAP_CHECK(h.map.AddMission(mission).ok(), "mission");
  for (const Eigen::Vector3d& p : points) {
    map::Landmark l;
    l.id = ids->Next<map::LandmarkId>();
    l.mission_id = h.mission;
    l.p_M = p;
    h.landmarks.push_back(l.id);
    LONGMAP_CHECK(h.map.AddLandmark(l).ok(), "landmark");
  }
  const sensors::RigCamera& camera = mission.rig.cameras[0];
  for (size_t i = 0; i < poses.size(); ++i) {
    map::Vertex v;
    v.id = ids->Next<map::VertexId>();
    v.mission_id = h.mission;
    v.t_ns = static_cast<core::TimeNs>(i) * 100'000'000;
    v.T_M_I = poses[i];
    v.frames.resize(1);
    const uint8_t descriptor[map::kDescriptorBytes] = {};
    for (const int l : observed[i]) {
      map::Keypoint kp;
      Eigen::Vector2d uv(100.0, 100.0);
      if (camera.camera.Project((poses[i] * camera.T_I_C).Inverse() * points[l], &uv)) kp.uv_px = uv;
      else kp.uv_px = {100.0, 100.0};
      v.frames[0].AddKeypoint(kp, descriptor, l);
      v.frames[0].landmark_ids.back() = h.landmarks[l];
    }
    h.vertices.push_back(v.id);
    LONGMAP_CHECK(h.map.AddVertex(std::move(v)).ok(), "vertex");
    if (i == 0) continue;
    map::ImuEdge imu;
    for (int s = 0; s <= 4; ++s) {
      sensors::ImuSample sample;
      sample.t_ns = static_cast<core::TimeNs>(i - 1) * 100'000'000 + s * 25'000'000;
      sample.accel_mps2 = Eigen::Vector3d(0, 0, 9.81 + 0.001 * static_cast<double>(i * 10 + s));
      imu.samples.push_back(sample);
    }
    LONGMAP_CHECK(h.map.AddEdge({ids->Next<map::EdgeId>(), h.vertices[i - 1], h.vertices[i], imu}).ok(), "imu");
    map::RelativePoseEdge rel;
    rel.T_A_B = poses[i - 1].Inverse() * poses[i];
    rel.covariance = core::Matrix6d::Identity() * 1e-4;
    LONGMAP_CHECK(h.map.AddEdge({ids->Next<map::EdgeId>(), h.vertices[i - 1], h.vertices[i], rel}).ok(), "rel");
  }
  return h;
}

}  // namespace longmap::testing
