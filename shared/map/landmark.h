#pragma once

// A landmark: a 3D point and the keypoints that observe it.
//
// Frame: the position is stored in the mission frame M of the landmark's mission (p_M), not in G
// and not relative to a vertex. Why: VIO estimates a mission's vertices and landmarks together in
// M, so they stay mutually consistent there; anchoring or re-anchoring a mission changes only its
// T_G_M and never rewrites its 100k landmarks; and, unlike maplab's landmarks stored relative to a
// "store vertex", removing or moving a vertex (keyframing, optimization) never has to re-express
// a landmark. The global position is T_G_M * p_M (Map::LandmarkPositionInGlobal).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "shared/map/id.h"

namespace longmap::map {

// maplab's quality enum values (landmark.h), minus kLocalizationSummaryLandmark.
enum class LandmarkQuality : uint8_t { kUnknown = 0, kBad = 1, kGood = 2 };
// "unknown", "bad", "good".
const char* LandmarkQualityName(LandmarkQuality quality);

// Which keypoint observes the landmark: vertex, camera (frame) index, keypoint index.
struct Observation {
  VertexId vertex_id;
  int camera_index = 0;
  int keypoint_index = 0;

  friend bool operator==(const Observation&, const Observation&) = default;
};

struct Landmark {
  LandmarkId id;
  MissionId mission_id;  // the frame of p_M
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
  LandmarkQuality quality = LandmarkQuality::kUnknown;
  std::optional<Eigen::Matrix3d> covariance_M;  // m^2, in M

  // Backlinks, maintained by Map (never edit them directly); order unspecified.
  std::vector<Observation> observations;
};

}  // namespace longmap::map
