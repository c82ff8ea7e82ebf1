#pragma once

// Structured synthetic maps for tests and benchmarks (never linked into production libraries):
// each mission drives a rig along a corridor (x forward, gentle sway in y, z and yaw) past a wall
// of landmarks at y ~ wall_distance_m; cameras look at the wall, and every keypoint is the real
// projection of its landmark through the EuRoC cam0 pinhole-radtan model, plus optional noise.
// Some keypoints observe nothing (clutter). Consecutive vertices are joined by IMU and
// relative-pose edges. The true landmark positions are returned beside the map, so tests can
// perturb the stored ones and check that an algorithm recovers the truth.

#include <cstdint>
#include <unordered_map>

#include <Eigen/Core>

#include "shared/map/map.h"
#include "shared/sensors/rig.h"

namespace longmap::testing {

struct SyntheticMapOptions {
  int num_missions = 1;
  int vertices_per_mission = 60;
  double vertex_spacing_m = 0.2;        // along x between consecutive vertices
  double vertex_period_s = 0.1;         // time between consecutive vertices
  int num_cameras = 1;                  // 1, or 2 for a stereo pair (0.11 m baseline)
  double landmarks_per_m = 30.0;        // landmark density along the wall
  double wall_distance_m = 4.0;         // mean distance from the path to the wall
  double pixel_noise_px = 0.0;          // standard deviation of keypoint noise
  double landmark_position_noise_m = 0.0;  // standard deviation of noise on the stored p_M
  double clutter_fraction = 0.1;        // extra keypoints observing nothing, per observed one
  double imu_rate_hz = 200.0;
  bool relative_pose_edges = true;
  bool ground_truth = true;
  uint64_t seed = 1;                    // for the geometry and noise (ids come from the generator)
};

struct SyntheticMap {
  map::Map map;
  std::unordered_map<map::LandmarkId, Eigen::Vector3d> true_p_M;
};

// EuRoC cam0 (pinhole-radtan, 752 x 480) looking along +y of the body, optionally with a second
// camera 0.11 m further along -x; the IMU is the EuRoC ADIS16448 defaults.
sensors::Rig MakeTestRig(int num_cameras = 1);

// The true pose of vertex `index` of a corridor mission (before any noise).
core::SE3 CorridorPose(int index, double spacing_m);

SyntheticMap BuildSyntheticMap(const SyntheticMapOptions& options, map::IdGenerator* ids);

}  // namespace longmap::testing
