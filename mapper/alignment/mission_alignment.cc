#include "mapper/alignment/mission_alignment.h"

#include <algorithm>
#include <deque>
#include <unordered_map>
#include <unordered_set>

#include "shared/core/log.h"

namespace longmap::alignment {

core::Status MissionAlignmentOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(database.Validate());
  LONGMAP_RETURN_IF_ERROR(query.Validate());
  LONGMAP_RETURN_IF_ERROR(ransac.Validate());
  if (vertex_stride < 1) {
    return core::InvalidArgument("alignment: vertex_stride must be >= 1, got " +
                                 std::to_string(vertex_stride));
  }
  if (min_localized_frames < 1) {
    return core::InvalidArgument("alignment: min_localized_frames must be >= 1, got " +
                                 std::to_string(min_localized_frames));
  }
  return core::Status::Ok();
}

namespace {

PairAlignment AlignPair(const map::Map& map, const loop_closure::PlaceDatabase& database,
                        const map::MissionId& database_mission, const map::MissionId& query_mission,
                        const MissionAlignmentOptions& options, core::ProgressReporter* progress) {
  PairAlignment pair;
  pair.database_mission = database_mission;
  pair.query_mission = query_mission;
  const map::Mission& mission = map.mission(query_mission);
  std::vector<TransformEstimate> estimates;
  const std::vector<map::VertexId>& vertices = map.MissionVertices(query_mission);
  for (size_t i = 0; i < vertices.size(); i += static_cast<size_t>(options.vertex_stride)) {
    const map::Vertex& vertex = map.vertex(vertices[i]);
    for (int c = 0; c < static_cast<int>(mission.rig.cameras.size()); ++c) {
      ++pair.queried_frames;
      if (progress != nullptr) progress->Add();
      const loc::LocalizationResult result = database.Query(map, vertices[i], c, {}, options.query);
      switch (result.status) {
        case loc::LocalizationStatus::kNoMatches: ++pair.no_matches; break;
        case loc::LocalizationStatus::kCovisibilityRejected: ++pair.covisibility_rejected; break;
        case loc::LocalizationStatus::kPoseRejected: ++pair.pose_rejected; break;
        case loc::LocalizationStatus::kLocalized: ++pair.localized_frames; break;
      }
      if (!result.localized()) continue;
      const core::SE3 T_M_C = vertex.T_M_I * mission.rig.cameras[c].T_I_C;
      TransformEstimate estimate;
      estimate.T = result.T_G_C * T_M_C.Inverse();
      const core::Matrix6d adjoint = T_M_C.Adjoint();
      estimate.covariance = adjoint * result.covariance_C * adjoint.transpose();
      estimates.push_back(estimate);
    }
  }
  // The callers validated the options, so the RANSAC cannot refuse them.
  const TransformRansacResult ransac = EstimateTransformRansac(estimates, options.ransac).value();
  pair.ransac_inliers = static_cast<int>(ransac.inliers.size());
  pair.inlier_ratio = ransac.inlier_ratio;
  pair.accepted = ransac.accepted && pair.localized_frames >= options.min_localized_frames;
  pair.T_G_M = ransac.T;
  pair.T_G_M_covariance = ransac.covariance;
  return pair;
}

}  // namespace

core::Expected<PairAlignment> AlignMissionToDatabase(const map::Map& map,
                                                     const loop_closure::PlaceDatabase& database,
                                                     const map::MissionId& database_mission,
                                                     const map::MissionId& query_mission,
                                                     const MissionAlignmentOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return AlignPair(map, database, database_mission, query_mission, options, nullptr);
}

namespace {

// Breadth first from the missions in `queue` (already in `known`) over the missions not in
// `known` or `excluded`; returns the missions it aligned, in order, and appends every pair tried.
std::vector<map::MissionId> AnchorBreadthFirst(map::Map* map, std::deque<map::MissionId> queue,
                                               std::unordered_set<map::MissionId>* known,
                                               const std::unordered_set<map::MissionId>& excluded,
                                               const MissionAlignmentOptions& options,
                                               const loc::DescriptorProjection& projection,
                                               core::ProgressReporter* progress,
                                               std::vector<PairAlignment>* pairs) {
  std::vector<map::MissionId> aligned;
  auto open = [&](const map::MissionId& id) { return !known->count(id) && !excluded.count(id); };
  while (!queue.empty()) {
    const map::MissionId database_mission = queue.front();
    queue.pop_front();
    if (std::none_of(map->mission_ids().begin(), map->mission_ids().end(), open)) break;
    const map::MissionId missions[] = {database_mission};
    // The database's positions in G use this mission's T_G_M, set on the map when it was aligned.
    auto database = loop_closure::PlaceDatabase::Build(*map, missions, projection, options.database);
    if (!database.ok()) {
      LONGMAP_LOG_WARN("alignment: mission {} cannot serve as a database: {}", database_mission.Hex(),
                       database.status().ToString());
      continue;
    }
    for (const map::MissionId& query : map->mission_ids()) {
      if (!open(query)) continue;
      PairAlignment pair = AlignPair(*map, *database, database_mission, query, options, progress);
      LONGMAP_LOG_INFO("alignment: {} against {}: {}/{} frames localized ({} without matches, {} rejected by "
                       "covisibility, {} by PnP), {} RANSAC inliers ({:.2f}): {}",
                       query.Hex(), database_mission.Hex(), pair.localized_frames, pair.queried_frames,
                       pair.no_matches, pair.covisibility_rejected, pair.pose_rejected, pair.ransac_inliers,
                       pair.inlier_ratio, pair.accepted ? "aligned" : "not aligned");
      pairs->push_back(pair);
      if (!pair.accepted) continue;
      map::Mission& mission = map->MutableMission(query);
      mission.T_G_M = pair.T_G_M;
      mission.T_G_M_covariance = pair.T_G_M_covariance;
      known->insert(query);
      queue.push_back(query);
      aligned.push_back(query);
    }
  }
  return aligned;
}

}  // namespace

core::Expected<MissionAlignmentReport> AlignMissions(map::Map* map,
                                                     const MissionAlignmentOptions& options,
                                                     const loc::DescriptorProjection* projection,
                                                     core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  MissionAlignmentReport report;
  if (map->num_missions() == 0) return report;
  std::deque<map::MissionId> queue;
  std::unordered_set<map::MissionId> known;
  for (const map::MissionId& id : map->mission_ids()) {
    if (map->mission(id).base_frame_known) {
      queue.push_back(id);
      known.insert(id);
    }
  }
  const bool any_known = !queue.empty();
  if (!any_known && map->num_missions() == 1) {
    map->MutableMission(map->mission_ids().front()).base_frame_known = true;
    report.known_before = map->mission_ids();
    return report;
  }
  if (known.size() == map->num_missions()) {
    report.known_before = map->mission_ids();
    return report;
  }
  loc::DescriptorProjection trained;
  if (projection == nullptr) {
    LONGMAP_ASSIGN_OR_RETURN(trained, loop_closure::LoadOrTrainProjection(*map, ""));
    projection = &trained;
  }
  // Errors can only come before this point, so the map changes only when the call succeeds.

  if (any_known) {
    report.known_before.assign(queue.begin(), queue.end());
    report.aligned = AnchorBreadthFirst(map, queue, &known, {}, options, *projection, progress, &report.pairs);
  } else {
    // No base frame known (maplab would mark the first mission known): every mission not reached
    // yet roots a breadth-first search of its own, and the largest component defines G (ties: the
    // earlier root). So a first mission that overlaps nothing does not leave the others unanchored.
    struct Component {
      map::MissionId root;
      std::vector<map::MissionId> aligned;
    };
    std::vector<Component> components;
    std::unordered_set<map::MissionId> reached;
    const std::unordered_map<map::MissionId, map::Mission> original = map->missions();
    for (const map::MissionId& root : map->mission_ids()) {
      if (reached.count(root)) continue;
      std::unordered_set<map::MissionId> component_known = {root};
      Component component{root, AnchorBreadthFirst(map, {root}, &component_known, reached, options, *projection,
                                                   progress, &report.pairs)};
      reached.insert(component_known.begin(), component_known.end());
      components.push_back(std::move(component));
    }
    const Component* best = &components.front();
    for (const Component& c : components) {
      if (c.aligned.size() > best->aligned.size()) best = &c;
    }
    report.known_before = {best->root};
    report.aligned = best->aligned;
    known = {best->root};
    known.insert(best->aligned.begin(), best->aligned.end());
    // Missions of the other components were aligned to a root that is not G: back to unknown.
    for (const Component& c : components) {
      if (&c == best) continue;
      for (const map::MissionId& id : c.aligned) map->MutableMission(id) = original.at(id);
    }
  }
  for (const map::MissionId& id : known) map->MutableMission(id).base_frame_known = true;
  for (const map::MissionId& id : map->mission_ids()) {
    if (!known.count(id)) report.unaligned.push_back(id);
  }
  return report;
}

}  // namespace longmap::alignment
