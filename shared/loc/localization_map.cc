// Export of a map::Map into a LocalizationMap: selection of landmarks, observations and keyframes,
// then the index. Storage is in localization_map_io.cc.

#include "shared/loc/localization_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

namespace longmap::loc {
namespace {

// What the selection keeps, with dense indices.
struct Selection {
  LocalizationDatabase database;
  std::vector<map::LandmarkId> landmark_ids;
  std::vector<LocalizationKeyframe> keyframes;
};

std::vector<map::MissionId> UsedMissions(const map::Map& map, const LocalizationMapOptions& options) {
  std::vector<map::MissionId> used;
  for (const map::MissionId& id : map.mission_ids()) {
    if (map.num_missions() == 1 || !options.require_known_base_frame || map.mission(id).base_frame_known) {
      used.push_back(id);
    }
  }
  return used;
}

core::Expected<Selection> Select(const map::Map& map, const LocalizationMapOptions& options,
                                 LocalizationMapBuildSummary* summary) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const std::vector<map::MissionId> missions = UsedMissions(map, options);
  const std::unordered_set<map::MissionId> used(missions.begin(), missions.end());
  LocalizationMapBuildSummary s;
  s.landmarks_in_map = static_cast<int64_t>(map.num_landmarks());

  // Keyframes first: a landmark counts only the observations of keyframes that are exported.
  Selection out;
  std::unordered_map<map::VertexId, uint32_t> keyframe_of;
  for (const map::MissionId& mission : missions) {
    for (const map::VertexId& id : map.MissionVertices(mission)) {
      const map::Vertex& v = map.vertex(id);
      keyframe_of.emplace(id, static_cast<uint32_t>(out.keyframes.size()));
      out.keyframes.push_back({id, mission, v.t_ns, map.T_G_I(id), v.T_W_I_ground_truth});
    }
  }
  std::unordered_set<map::LandmarkId> kept;
  for (const auto& [id, landmark] : map.landmarks()) {
    if (!used.count(landmark.mission_id)) {
      ++s.landmarks_unanchored;
      continue;
    }
    const bool quality_ok = options.good_landmarks_only ? landmark.quality == map::LandmarkQuality::kGood
                                                        : landmark.quality != map::LandmarkQuality::kBad;
    if (!quality_ok) {
      ++s.landmarks_bad_quality;
      continue;
    }
    const auto observers = std::count_if(landmark.observations.begin(), landmark.observations.end(),
                                         [&](const map::Observation& o) { return keyframe_of.count(o.vertex_id) != 0; });
    if (observers < options.min_observers) {
      ++s.landmarks_few_observers;
      continue;
    }
    kept.insert(id);
  }
  // Landmark indices in order of first observation (keyframe order, then camera, then keypoint),
  // so that the export is deterministic although the map's tables are hashed.
  std::unordered_map<map::LandmarkId, uint32_t> landmark_index;
  LocalizationDatabase& db = out.database;
  for (uint32_t f = 0; f < out.keyframes.size(); ++f) {
    const map::Vertex& v = map.vertex(out.keyframes[f].vertex_id);
    for (const map::VisualFrame& frame : v.frames) {
      for (size_t k = 0; k < frame.size(); ++k) {
        const map::LandmarkId& lid = frame.landmark_ids[k];
        if (!lid.valid() || !kept.count(lid)) continue;
        auto [it, inserted] = landmark_index.try_emplace(lid, static_cast<uint32_t>(out.landmark_ids.size()));
        if (inserted) {
          out.landmark_ids.push_back(lid);
          db.p_G_landmarks.push_back(map.LandmarkPositionInGlobal(lid));
        }
        Descriptor d;
        std::memcpy(d.bytes.data(), frame.descriptor(k), kDescriptorBytes);
        db.descriptors.push_back(d);
        db.landmark_of.push_back(it->second);
        db.keyframe_of.push_back(f);
      }
    }
  }
  db.num_keyframes = static_cast<uint32_t>(out.keyframes.size());
  s.landmarks_kept = static_cast<int64_t>(out.landmark_ids.size());
  s.observations_kept = static_cast<int64_t>(db.num_observations());
  if (summary != nullptr) *summary = s;
  if (db.num_observations() == 0) {
    return core::InvalidArgument(
        "localization map: no observation survives the selection (" + std::to_string(s.landmarks_in_map) +
        " landmarks in the map: " + std::to_string(s.landmarks_bad_quality) + " not good quality, " +
        std::to_string(s.landmarks_few_observers) + " with fewer than " + std::to_string(options.min_observers) +
        " observers, " + std::to_string(s.landmarks_unanchored) +
        " in missions without a known base frame; run filter-landmarks first?)");
  }
  LONGMAP_RETURN_IF_ERROR(db.Validate());
  return out;
}

}  // namespace

core::Status LocalizationMapOptions::Validate() const {
  if (min_observers < 1) {
    return core::InvalidArgument("localization map: min_observers must be >= 1, got " +
                                 std::to_string(min_observers));
  }
  return index.Validate();
}

size_t LocalizationMap::num_keyframes_with_ground_truth() const {
  return static_cast<size_t>(std::count_if(keyframes_.begin(), keyframes_.end(),
                                           [](const LocalizationKeyframe& k) { return k.T_W_I_ground_truth.has_value(); }));
}

core::Expected<LocalizationMap> LocalizationMap::FromParts(InvertedMultiIndex index,
                                                           std::vector<Eigen::Vector3d> p_G_landmarks,
                                                           std::vector<map::LandmarkId> landmark_ids,
                                                           std::vector<LocalizationKeyframe> keyframes) {
  if (landmark_ids.size() != p_G_landmarks.size()) {
    return core::InvalidArgument("localization map: " + std::to_string(p_G_landmarks.size()) + " positions but " +
                                 std::to_string(landmark_ids.size()) + " landmark ids");
  }
  if (index.landmark_bound() > p_G_landmarks.size()) {
    return core::InvalidArgument("localization map: the index refers to landmark " +
                                 std::to_string(index.landmark_bound() - 1) + " of " +
                                 std::to_string(p_G_landmarks.size()));
  }
  for (uint32_t k : index.arrays().keyframes) {
    if (k >= keyframes.size()) {
      return core::InvalidArgument("localization map: the index refers to keyframe " + std::to_string(k) + " of " +
                                   std::to_string(keyframes.size()));
    }
  }
  LocalizationMap out;
  out.index_ = std::move(index);
  out.p_G_landmarks_ = std::move(p_G_landmarks);
  out.landmark_ids_ = std::move(landmark_ids);
  out.keyframes_ = std::move(keyframes);
  return out;
}

core::Expected<LocalizationMap> BuildLocalizationMap(const map::Map& map, const DescriptorProjection& projection,
                                                     const LocalizationMapOptions& options,
                                                     LocalizationMapBuildSummary* summary) {
  LocalizationMapBuildSummary s;
  LONGMAP_ASSIGN_OR_RETURN(Selection selection, Select(map, options, &s));
  if (projection.dimension() < 2) {
    return core::InvalidArgument("localization map: the projection needs >= 2 dimensions, got " +
                                 std::to_string(projection.dimension()));
  }
  // sqrt(n) words per half give about one entry per cell (Babenko & Lempitsky's operating point);
  // fewer would put whole keyframes into one cell, more would leave k-means words without points.
  const size_t n = selection.database.num_observations();
  MultiIndexBuildOptions build = options.index;
  const int sqrt_n = static_cast<int>(std::sqrt(static_cast<double>(n)));
  build.num_words = std::min({build.num_words, std::max(8, sqrt_n), static_cast<int>(n)});
  s.num_words = build.num_words;
  LONGMAP_ASSIGN_OR_RETURN(InvertedMultiIndex index, InvertedMultiIndex::Build(projection, selection.database, build));
  LocalizationMap out;
  out.index_ = std::move(index);
  out.p_G_landmarks_ = std::move(selection.database.p_G_landmarks);
  out.landmark_ids_ = std::move(selection.landmark_ids);
  out.keyframes_ = std::move(selection.keyframes);
  if (summary != nullptr) *summary = s;
  return out;
}

core::Expected<TrackDescriptors> CollectTrackDescriptors(const map::Map& map, const LocalizationMapOptions& options) {
  LONGMAP_ASSIGN_OR_RETURN(Selection selection, Select(map, options, nullptr));
  return TrackDescriptors{std::move(selection.database.descriptors), std::move(selection.database.landmark_of)};
}

}  // namespace longmap::loc
