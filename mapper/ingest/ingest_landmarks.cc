#include "mapper/ingest/ingest_landmarks.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <unordered_set>

#include "mapper/triangulation/triangulation.h"
#include "shared/core/text.h"

namespace longmap::ingest {
namespace {

struct Ray {
  map::Observation observation;
  core::SE3 T_C_M;
  const sensors::Camera* camera = nullptr;
  Eigen::Vector2d uv_px;
  Eigen::Vector3d centre_M;
  Eigen::Vector3d bearing_M;  // unit
};

// Reprojection error (px) of p_M in the ray's camera; +inf behind the camera or off the model.
double ReprojectionError(const Ray& ray, const Eigen::Vector3d& p_M) {
  const Eigen::Vector3d p_C = ray.T_C_M * p_M;
  Eigen::Vector2d uv;
  if (p_C.z() <= 0.0 || !ray.camera->Project(p_C, &uv)) {
    return std::numeric_limits<double>::infinity();
  }
  return (uv - ray.uv_px).norm();
}

std::optional<Eigen::Vector3d> Triangulate(const std::vector<Ray>& rays, double min_angle_deg) {
  std::vector<Eigen::Vector3d> centres, bearings;
  for (const Ray& r : rays) {
    centres.push_back(r.centre_M);
    bearings.push_back(r.bearing_M);
  }
  return triangulation::TriangulateRays(centres, bearings, min_angle_deg);
}

int CountVertices(const std::vector<Ray>& rays) {
  std::unordered_set<map::VertexId> vertices;
  for (const Ray& r : rays) vertices.insert(r.observation.vertex_id);
  return static_cast<int>(vertices.size());
}

enum class TrackOutcome { kAccepted, kShort, kDegenerate, kInconsistent };

// Steps 1-3 of the header; on acceptance `rays` holds the kept observations.
TrackOutcome TriangulateTrack(const TrackLandmarkOptions& options, std::vector<Ray>* rays,
                              Eigen::Vector3d* p_M) {
  const auto is_short = [&](const std::vector<Ray>& r) {
    return static_cast<int>(r.size()) < options.min_observations ||
           CountVertices(r) < options.min_vertices;
  };
  if (is_short(*rays)) return TrackOutcome::kShort;
  const size_t initial = rays->size();
  std::optional<Eigen::Vector3d> X = Triangulate(*rays, options.min_ray_angle_deg);
  for (int round = 0; round < 2 && X; ++round) {
    std::vector<Ray> kept;
    for (const Ray& r : *rays) {
      if (ReprojectionError(r, *X) <= options.max_reprojection_error_px) kept.push_back(r);
    }
    if (kept.size() == rays->size()) break;
    if (2 * kept.size() < initial) return TrackOutcome::kInconsistent;
    *rays = std::move(kept);
    if (is_short(*rays)) return TrackOutcome::kShort;
    X = Triangulate(*rays, options.min_ray_angle_deg);
  }
  if (!X) return TrackOutcome::kDegenerate;
  for (const Ray& r : *rays) {
    if (ReprojectionError(r, *X) > options.max_reprojection_error_px) {
      return TrackOutcome::kInconsistent;
    }
  }
  *p_M = *X;
  return TrackOutcome::kAccepted;
}

}  // namespace

core::Status TrackLandmarkOptions::Validate() const {
  const auto bad = [](const std::string& field, const std::string& value,
                      const std::string& expected) {
    return core::InvalidArgument("TrackLandmarkOptions: field '" + field + "': expected " +
                                 expected + ", got " + value);
  };
  if (min_observations < 2) {
    return bad("min_observations", std::to_string(min_observations), ">= 2");
  }
  if (min_vertices < 1) return bad("min_vertices", std::to_string(min_vertices), ">= 1");
  if (!(min_ray_angle_deg > 0.0 && min_ray_angle_deg < 90.0)) {
    return bad("min_ray_angle_deg", core::FormatDouble(min_ray_angle_deg), "in (0, 90) deg");
  }
  if (!(max_reprojection_error_px > 0.0)) {
    return bad("max_reprojection_error_px", core::FormatDouble(max_reprojection_error_px),
               "> 0 px");
  }
  if (max_refinement_iterations < 0) {
    return bad("max_refinement_iterations", std::to_string(max_refinement_iterations), ">= 0");
  }
  return quality.Validate();
}

void TrackCollector::Add(int segment, uint64_t track_id, const map::Observation& observation) {
  auto it = current_.find(track_id);
  if (it == current_.end() || it->second.segment != segment) {
    tracks_.emplace_back();
    it = current_.insert_or_assign(track_id, Current{segment, tracks_.size() - 1}).first;
  }
  tracks_[it->second.index].push_back(observation);
}

core::Expected<TrackLandmarkStats> AddTrackLandmarks(
    const std::vector<std::vector<map::Observation>>& tracks, const map::MissionId& mission_id,
    const TrackLandmarkOptions& options, map::IdGenerator* ids, map::Map* map) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (!map->HasMission(mission_id)) {
    return core::InvalidArgument("AddTrackLandmarks: no mission " + mission_id.Hex());
  }
  const map::Mission& mission = map->mission(mission_id);
  const core::SE3 T_M_G = mission.T_G_M.Inverse();
  TrackLandmarkStats stats;
  std::vector<Ray> rays;
  for (const std::vector<map::Observation>& track : tracks) {
    ++stats.tracks;
    rays.clear();
    for (const map::Observation& o : track) {
      const map::Vertex& v = map->vertex(o.vertex_id);
      const sensors::Camera& camera = mission.rig.cameras[o.camera_index].camera;
      const map::Keypoint& kp = v.frames[o.camera_index].keypoints[o.keypoint_index];
      Eigen::Vector3d bearing_C;
      if (!camera.Unproject(kp.uv_px, &bearing_C)) continue;
      const core::SE3 T_M_C = T_M_G * map->T_G_C(o.vertex_id, o.camera_index);
      rays.push_back({o, T_M_C.Inverse(), &camera, kp.uv_px, T_M_C.t(),
                      T_M_C.q() * bearing_C.normalized()});
    }
    const size_t observed = rays.size();
    Eigen::Vector3d p_M;
    switch (TriangulateTrack(options, &rays, &p_M)) {
      case TrackOutcome::kShort:
        ++stats.rejected_short;
        continue;
      case TrackOutcome::kDegenerate:
        ++stats.rejected_degenerate;
        continue;
      case TrackOutcome::kInconsistent:
        ++stats.rejected_inconsistent;
        continue;
      case TrackOutcome::kAccepted:
        break;
    }
    stats.observations_dropped += static_cast<int64_t>(observed - rays.size());
    map::Landmark landmark;
    landmark.id = ids->Next<map::LandmarkId>();
    landmark.mission_id = mission_id;
    landmark.p_M = p_M;
    const map::LandmarkId id = landmark.id;
    LONGMAP_RETURN_IF_ERROR(map->AddLandmark(std::move(landmark)));
    for (const Ray& r : rays) LONGMAP_RETURN_IF_ERROR(map->AddObservation(id, r.observation));
    ++stats.landmarks;
  }

  // Joint refinement, then the observations the refined points cannot explain.
  triangulation::TriangulationOptions refine;
  refine.min_observations = options.min_observations;
  refine.max_iterations = options.max_refinement_iterations;
  refine.min_ray_angle_deg = options.min_ray_angle_deg;
  refine.quality = options.quality;
  LONGMAP_RETURN_IF_ERROR(triangulation::RetriangulateLandmarks(map, refine).status());
  std::vector<map::LandmarkId> mission_landmarks;
  for (const auto& [id, l] : map->landmarks()) {
    if (l.mission_id == mission_id) mission_landmarks.push_back(id);
  }
  double error_sum_px = 0.0;
  int64_t error_count = 0;
  for (const map::LandmarkId& id : mission_landmarks) {
    const map::Landmark& l = map->landmark(id);
    std::vector<map::Observation> outliers;
    std::vector<double> errors;
    for (const map::Observation& o : l.observations) {
      const map::Vertex& v = map->vertex(o.vertex_id);
      Ray r;
      r.T_C_M = (T_M_G * map->T_G_C(o.vertex_id, o.camera_index)).Inverse();
      r.camera = &mission.rig.cameras[o.camera_index].camera;
      r.uv_px = v.frames[o.camera_index].keypoints[o.keypoint_index].uv_px;
      const double e = ReprojectionError(r, l.p_M);
      if (e > options.max_reprojection_error_px) {
        outliers.push_back(o);
      } else {
        errors.push_back(e);
      }
    }
    for (const map::Observation& o : outliers) LONGMAP_RETURN_IF_ERROR(map->RemoveObservation(o));
    stats.observations_dropped += static_cast<int64_t>(outliers.size());
    std::unordered_set<map::VertexId> vertices;
    for (const map::Observation& o : map->landmark(id).observations) vertices.insert(o.vertex_id);
    if (static_cast<int>(errors.size()) < options.min_observations ||
        static_cast<int>(vertices.size()) < options.min_vertices) {
      LONGMAP_RETURN_IF_ERROR(map->RemoveLandmark(id));
      --stats.landmarks;
      ++stats.rejected_inconsistent;
      continue;
    }
    for (double e : errors) error_sum_px += e;
    error_count += static_cast<int64_t>(errors.size());
  }
  if (error_count > 0) stats.mean_reprojection_error_px = error_sum_px / error_count;
  LONGMAP_ASSIGN_OR_RETURN(const landmark_quality::LandmarkQualityResult quality,
                           landmark_quality::UpdateLandmarkQuality(map, options.quality));
  stats.good = quality.good;
  stats.bad = quality.bad;
  return stats;
}

}  // namespace longmap::ingest
