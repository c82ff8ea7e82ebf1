#include "mapper/loop_closure/place_database.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_set>

#include "shared/loc/localization_map.h"

namespace longmap::loop_closure {

core::Status PlaceDatabaseOptions::Validate() const {
  if (min_observers < 1) {
    return core::InvalidArgument("place database: min_observers must be >= 1, got " +
                                 std::to_string(min_observers));
  }
  return index.Validate();
}

core::Status PlaceQueryOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(retrieval.Validate());
  LONGMAP_RETURN_IF_ERROR(covisibility.Validate());
  return ransac.Validate();
}

core::Expected<loc::DescriptorProjection> LoadOrTrainProjection(
    const map::Map& map, const std::string& projection_file,
    const loc::ProjectionTrainingOptions& training) {
  if (!projection_file.empty()) {
    auto loaded = loc::DescriptorProjection::Load(projection_file);
    if (!loaded.ok()) return loaded.status().WithContext("descriptor projection");
    return loaded;
  }
  // Every mission, anchored or not: the projection only needs tracks, not positions in G.
  loc::LocalizationMapOptions selection;
  selection.require_known_base_frame = false;
  LONGMAP_ASSIGN_OR_RETURN(loc::TrackDescriptors tracks,
                           loc::CollectTrackDescriptors(map, selection));
  auto trained = loc::DescriptorProjection::Train(tracks.descriptors, tracks.track_ids, training);
  if (!trained.ok()) return trained.status().WithContext("training the descriptor projection on the map");
  return trained;
}

core::Expected<PlaceDatabase> PlaceDatabase::Build(const map::Map& map,
                                                   std::span<const map::MissionId> missions,
                                                   const loc::DescriptorProjection& projection,
                                                   const PlaceDatabaseOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  PlaceDatabase db;
  const std::unordered_set<map::MissionId> used(missions.begin(), missions.end());
  for (const map::MissionId& mission : missions) {
    if (!map.HasMission(mission)) return core::NotFound("place database: mission " + mission.Hex());
    for (const map::VertexId& v : map.MissionVertices(mission)) {
      db.keyframe_of_vertex_.emplace(v, static_cast<uint32_t>(db.keyframe_vertices_.size()));
      db.keyframe_vertices_.push_back(v);
    }
  }
  auto selected = [&](const map::Landmark& landmark) {
    if (!used.count(landmark.mission_id)) return false;
    const bool quality_ok = options.good_landmarks_only
                                ? landmark.quality == map::LandmarkQuality::kGood
                                : landmark.quality != map::LandmarkQuality::kBad;
    return quality_ok && static_cast<int>(landmark.observations.size()) >= options.min_observers;
  };

  // Landmarks indexed in order of first observation (keyframe, camera, keypoint): the map's
  // tables are hashed, and a deterministic database gives deterministic alignments.
  loc::LocalizationDatabase database;
  std::unordered_map<map::LandmarkId, uint32_t> landmark_index;
  for (uint32_t f = 0; f < db.keyframe_vertices_.size(); ++f) {
    const map::Vertex& vertex = map.vertex(db.keyframe_vertices_[f]);
    for (const map::VisualFrame& frame : vertex.frames) {
      for (size_t k = 0; k < frame.size(); ++k) {
        const map::LandmarkId& id = frame.landmark_ids[k];
        if (!id.valid()) continue;
        auto it = landmark_index.find(id);
        if (it == landmark_index.end()) {
          const map::Landmark& landmark = map.landmark(id);
          // A landmark of a mission outside the set may be observed from inside it (after a
          // merge); it is not in G unless its mission is.
          if (!selected(landmark)) continue;
          it = landmark_index.emplace(id, static_cast<uint32_t>(db.landmark_ids_.size())).first;
          db.landmark_ids_.push_back(id);
          database.p_G_landmarks.push_back(map.LandmarkPositionInGlobal(id));
        }
        loc::Descriptor d;
        std::memcpy(d.bytes.data(), frame.descriptor(k), loc::kDescriptorBytes);
        database.descriptors.push_back(d);
        database.landmark_of.push_back(it->second);
        database.keyframe_of.push_back(f);
      }
    }
  }
  database.num_keyframes = static_cast<uint32_t>(db.keyframe_vertices_.size());
  const size_t n = database.num_observations();
  if (n == 0) {
    return core::InvalidArgument("place database: no observation of a good landmark with >= " +
                                 std::to_string(options.min_observers) + " observers in " +
                                 std::to_string(missions.size()) + " mission(s)");
  }

  // Landmark -> keyframes, for choosing the database vertex of a loop closure.
  const size_t num_landmarks = db.landmark_ids_.size();
  std::vector<std::pair<uint32_t, uint32_t>> pairs(n);
  for (size_t i = 0; i < n; ++i) pairs[i] = {database.landmark_of[i], database.keyframe_of[i]};
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  db.landmark_keyframe_offsets_.assign(num_landmarks + 1, 0);
  for (const auto& [landmark, keyframe] : pairs) ++db.landmark_keyframe_offsets_[landmark + 1];
  for (size_t l = 0; l < num_landmarks; ++l) {
    db.landmark_keyframe_offsets_[l + 1] += db.landmark_keyframe_offsets_[l];
  }
  db.landmark_keyframes_.reserve(pairs.size());
  for (const auto& pair : pairs) db.landmark_keyframes_.push_back(pair.second);

  // sqrt(n) words per half: about one entry per cell (see loc::BuildLocalizationMap).
  loc::MultiIndexBuildOptions build = options.index;
  const int sqrt_n = static_cast<int>(std::sqrt(static_cast<double>(n)));
  build.num_words = std::min({build.num_words, std::max(8, sqrt_n), static_cast<int>(n)});
  LONGMAP_ASSIGN_OR_RETURN(db.index_, loc::InvertedMultiIndex::Build(projection, database, build));
  db.p_G_landmarks_ = std::move(database.p_G_landmarks);
  const std::span<const uint32_t> observations = db.index_.arrays().observations;
  db.entry_of_observation_.resize(observations.size());
  for (uint32_t e = 0; e < observations.size(); ++e) db.entry_of_observation_[observations[e]] = e;
  return db;
}

int64_t PlaceDatabase::KeyframeOf(const map::VertexId& vertex_id) const {
  const auto it = keyframe_of_vertex_.find(vertex_id);
  return it == keyframe_of_vertex_.end() ? -1 : static_cast<int64_t>(it->second);
}

std::span<const uint32_t> PlaceDatabase::KeyframesSeeing(uint32_t landmark) const {
  LONGMAP_CHECK(landmark < landmark_ids_.size(), "landmark index outside the database");
  return std::span<const uint32_t>(landmark_keyframes_)
      .subspan(landmark_keyframe_offsets_[landmark],
               landmark_keyframe_offsets_[landmark + 1] - landmark_keyframe_offsets_[landmark]);
}

void PlaceDatabase::RetrieveAllowed(std::span<const loc::Descriptor> queries,
                                    std::span<const uint8_t> excluded_keyframes,
                                    const loc::MultiIndexQueryOptions& options, loc::MultiIndexScratch* scratch,
                                    std::vector<loc::IndexMatch>* matches) const {
  const loc::MultiIndexArrays arrays = index_.arrays();
  const size_t k = static_cast<size_t>(options.num_neighbors > 0 ? options.num_neighbors
                                                                 : loc::AutoNumNeighbors(index_.size()));
  std::vector<uint32_t> candidates;
  std::vector<std::pair<int, uint32_t>> ranked;  // (Hamming bits, entry)
  for (size_t q = 0; q < queries.size(); ++q) {
    index_.Candidates(queries[q], options, scratch, &candidates);
    ranked.clear();
    for (uint32_t observation : candidates) {
      const uint32_t e = entry_of_observation_[observation];
      if (excluded_keyframes[arrays.keyframes[e]]) continue;
      const int distance = loc::HammingDistance(queries[q], arrays.descriptors[e]);
      if (distance <= options.max_hamming_distance) ranked.emplace_back(distance, e);
    }
    const size_t keep = std::min(k, ranked.size());
    std::partial_sort(ranked.begin(), ranked.begin() + keep, ranked.end());
    for (size_t r = 0; r < keep; ++r) {
      const uint32_t e = ranked[r].second;
      matches->push_back({static_cast<uint32_t>(q), arrays.observations[e], arrays.landmarks[e], arrays.keyframes[e],
                          static_cast<float>(ranked[r].first)});
    }
  }
}

loc::LocalizationResult PlaceDatabase::Query(const map::Map& map, const map::VertexId& vertex_id,
                                             int camera_index,
                                             std::span<const uint8_t> excluded_keyframes,
                                             const PlaceQueryOptions& options) const {
  LONGMAP_CHECK(excluded_keyframes.empty() || excluded_keyframes.size() == num_keyframes(),
                "one exclusion flag per database keyframe");
  const map::Vertex& vertex = map.vertex(vertex_id);
  const sensors::RigCamera& rig_camera = map.mission(vertex.mission_id).rig.cameras.at(camera_index);
  const map::VisualFrame& frame = vertex.frames.at(camera_index);
  loc::LocalizationResult result;

  // Query keypoints: those the camera model can unproject, with their stored descriptors.
  std::vector<Eigen::Vector2d> pixels(frame.size());
  for (size_t k = 0; k < frame.size(); ++k) pixels[k] = frame.keypoints[k].uv_px;
  std::vector<Eigen::Vector3d> all_bearings;
  std::vector<uint8_t> valid;
  loc::BearingsFromPixels(rig_camera.camera, pixels, &all_bearings, &valid);
  std::vector<Eigen::Vector3d> bearings;
  std::vector<loc::Descriptor> descriptors;
  std::vector<uint32_t> keypoint_of_query;
  for (size_t k = 0; k < frame.size(); ++k) {
    if (!valid[k]) continue;
    loc::Descriptor d;
    std::memcpy(d.bytes.data(), frame.descriptor(k), loc::kDescriptorBytes);
    descriptors.push_back(d);
    bearings.push_back(all_bearings[k]);
    keypoint_of_query.push_back(static_cast<uint32_t>(k));
  }
  if (descriptors.empty()) return result;

  loc::MultiIndexScratch scratch;
  std::vector<loc::IndexMatch> matches;
  if (excluded_keyframes.empty()) {
    index_.Query(descriptors, options.retrieval, &scratch, &matches);
  } else {
    RetrieveAllowed(descriptors, excluded_keyframes, options.retrieval, &scratch, &matches);
  }
  result.num_matches = static_cast<int>(matches.size());
  if (matches.empty()) return result;

  const loc::CovisibilityResult covisible = loc::FilterByCovisibility(matches, options.covisibility);
  result.num_correspondences = static_cast<int>(covisible.correspondences.size());
  if (!covisible.accepted) {
    result.status = loc::LocalizationStatus::kCovisibilityRejected;
    return result;
  }
  const auto& corr = covisible.correspondences;
  std::vector<Eigen::Vector3d> corr_bearings(corr.size());
  std::vector<Eigen::Vector3d> corr_points(corr.size());
  std::vector<uint32_t> corr_keypoints(corr.size());
  for (size_t i = 0; i < corr.size(); ++i) {
    corr_bearings[i] = bearings[corr[i].query];
    corr_points[i] = p_G_landmarks_[corr[i].landmark];
    corr_keypoints[i] = corr[i].query;
  }
  loc::AbsolutePoseRansacOptions ransac = options.ransac;
  ransac.focal_length_px = 0.5 * (rig_camera.camera.fx() + rig_camera.camera.fy());
  const loc::AbsolutePoseResult pose =
      loc::EstimateAbsolutePose(corr_bearings, corr_points, corr_keypoints, ransac);
  result.pose_outcome = pose.outcome;
  result.T_G_C = pose.T_G_C;
  result.covariance_C = pose.covariance;
  result.inlier_ratio = pose.inlier_ratio;
  for (uint32_t i : pose.inliers) {
    loc::Correspondence c = corr[i];
    c.query = keypoint_of_query[c.query];  // back to the frame's keypoint index
    result.inliers.push_back(c);
  }
  // T_G_I = T_G_C T_C_I; T_G_C Exp(xi) T_C_I = T_G_I Exp(Ad(T_I_C) xi).
  result.T_G_I = pose.T_G_C * rig_camera.T_I_C.Inverse();
  const core::Matrix6d adjoint = rig_camera.T_I_C.Adjoint();
  result.covariance_I = adjoint * pose.covariance * adjoint.transpose();
  result.status = pose.accepted() ? loc::LocalizationStatus::kLocalized
                                  : loc::LocalizationStatus::kPoseRejected;
  return result;
}

}  // namespace longmap::loop_closure
