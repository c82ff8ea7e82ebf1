#include "mapper/landmark_merging/landmark_merging.h"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <vector>

#include "shared/core/text.h"
#include "shared/core/union_find.h"

namespace longmap::landmark_merging {

core::Status LandmarkMergingOptions::Validate() const {
  if (!(max_distance_m > 0.0)) {
    return core::InvalidArgument("landmark merging: max_distance_m " + core::FormatDouble(max_distance_m) +
                                 ": expected > 0");
  }
  return quality.Validate();
}

core::Expected<LandmarkMergingReport> MergeLandmarks(map::Map* map,
                                                     std::span<const loop_closure::LandmarkMatch> matches,
                                                     const LandmarkMergingOptions& options,
                                                     core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LandmarkMergingReport report;
  report.matches = static_cast<int64_t>(matches.size());
  auto anchored = [&](const map::Landmark& l) {
    return map->num_missions() == 1 || map->mission(l.mission_id).base_frame_known;
  };

  // 1-2: gate the matches and group them.
  std::unordered_map<map::LandmarkId, size_t> index;
  std::vector<map::LandmarkId> ids;
  auto index_of = [&](const map::LandmarkId& id) {
    auto [it, inserted] = index.try_emplace(id, ids.size());
    if (inserted) ids.push_back(id);
    return it->second;
  };
  std::vector<std::pair<size_t, size_t>> accepted;
  for (const loop_closure::LandmarkMatch& match : matches) {
    if (match.query == match.matched || !map->HasLandmark(match.query) || !map->HasLandmark(match.matched)) {
      ++report.rejected_missing;
      continue;
    }
    if (!anchored(map->landmark(match.query)) || !anchored(map->landmark(match.matched))) {
      ++report.rejected_unanchored;
      continue;
    }
    const double distance_m =
        (map->LandmarkPositionInGlobal(match.query) - map->LandmarkPositionInGlobal(match.matched)).norm();
    if (distance_m > options.max_distance_m) {
      ++report.rejected_distance;
      continue;
    }
    accepted.emplace_back(index_of(match.query), index_of(match.matched));
  }
  core::UnionFind sets(ids.size());
  for (const auto& [a, b] : accepted) sets.Union(a, b);
  // Groups by their smallest member, members in first-seen order (deterministic).
  std::map<size_t, std::vector<size_t>> groups;
  for (size_t i = 0; i < ids.size(); ++i) groups[sets.Smallest(i)].push_back(i);

  // 3-4: merge each group into its best-observed landmark.
  for (const auto& [root, members] : groups) {
    if (progress != nullptr) progress->Add();
    if (members.size() < 2) continue;
    map::LandmarkId kept = ids[members.front()];
    for (size_t m : members) {
      const map::LandmarkId& id = ids[m];
      const size_t n = map->landmark(id).observations.size();
      const size_t n_kept = map->landmark(kept).observations.size();
      if (n > n_kept || (n == n_kept && id < kept)) kept = id;
    }
    const map::MissionId kept_mission = map->landmark(kept).mission_id;
    const core::SE3 T_Mk_G = map->mission(kept_mission).T_G_M.Inverse();
    Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();
    double weight = 0.0;
    for (size_t m : members) {
      const map::Landmark& l = map->landmark(ids[m]);
      const double w = static_cast<double>(std::max<size_t>(1, l.observations.size()));
      weighted_sum += w * (T_Mk_G * map->LandmarkPositionInGlobal(l.id));
      weight += w;
    }
    for (size_t m : members) {
      const map::LandmarkId id = ids[m];
      if (id == kept) continue;
      const std::vector<map::Observation> observations = map->landmark(id).observations;
      for (const map::Observation& o : observations) {
        LONGMAP_CHECK(map->RemoveObservation(o).ok(), "unlinking an existing observation");
        LONGMAP_CHECK(map->AddObservation(kept, o).ok(), "relinking a keypoint to an existing landmark");
        ++report.observations_moved;
      }
      if (map->landmark(id).mission_id != kept_mission) ++report.across_missions;
      LONGMAP_CHECK(map->RemoveLandmark(id).ok(), "removing an emptied landmark");
      ++report.landmarks_merged;
    }
    map::Landmark& merged = map->MutableLandmark(kept);
    merged.p_M = weighted_sum / weight;
    merged.covariance_M.reset();  // no longer the estimate it was computed for
    merged.quality = landmark_quality::EvaluateLandmarkQuality(*map, merged, options.quality);
    ++report.groups;
  }
  return report;
}

}  // namespace longmap::landmark_merging
