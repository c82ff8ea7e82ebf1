#include "mapper/keyframing/keyframing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <iterator>
#include <optional>
#include <queue>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace longmap::keyframing {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

bool HasLoopClosure(const map::Map& map, const map::VertexId& id) {
  for (const map::EdgeId& e : map.VertexEdges(id)) {
    if (map.edge(e).type() == map::EdgeType::kLoopClosure) return true;
  }
  return false;
}

// Merges the vertices strictly between keyframes `a` and `b` (consecutive keyframes of one
// mission into `a`. The landmarks the dropped vertices observed go into *touched.
core::Status MergeRun(map::Map* map, const map::VertexId& a, const map::VertexId& b,
                      KeyframingResult* result, std::unordered_set<map::LandmarkId>* touched) {
  std::vector<map::VertexId> chain = {a};
  while (chain.back() != b) chain.push_back(map->NextVertex(chain.back()));
  if (chain.size() == 2) return core::Status::Ok();

  // IMU: concatenate if every link has an IMU edge.
  std::vector<map::EdgeId> imu_ids;
  std::vector<map::EdgeId> rel_ids;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    imu_ids.push_back(map->FindEdge(chain[i], chain[i + 1], map::EdgeType::kImu));
    rel_ids.push_back(map->FindEdge(chain[i], chain[i + 1], map::EdgeType::kRelativePose));
  }
  auto all_valid = [](const std::vector<map::EdgeId>& ids) {
    for (const map::EdgeId& id : ids) {
      if (!id.valid()) return false;
    }
    return true;
  };
  std::optional<map::Edge> merged_imu;
  if (all_valid(imu_ids)) {
    map::ImuEdge imu;
    for (const map::EdgeId& id : imu_ids) {
      for (const sensors::ImuSample& s : std::get<map::ImuEdge>(map->edge(id).data).samples) {
        // Consecutive edges may share their boundary sample; keep it once.
        if (!imu.samples.empty() && s.t_ns <= imu.samples.back().t_ns) continue;
        imu.samples.push_back(s);
      }
    }
    // The merged edge reuses the first link's id: unique, and no generator needed.
    merged_imu = map::Edge{imu_ids.front(), a, b, std::move(imu)};
    result->imu_edges_merged += static_cast<int64_t>(imu_ids.size());
  }
  std::optional<map::Edge> merged_rel;
  if (all_valid(rel_ids)) {
    map::RelativePoseEdge total = std::get<map::RelativePoseEdge>(map->edge(rel_ids.front()).data);
    for (size_t i = 1; i < rel_ids.size(); ++i) {
      const auto& next = std::get<map::RelativePoseEdge>(map->edge(rel_ids[i]).data);
      const core::Matrix6d Ad = next.T_A_B.Inverse().Adjoint();
      total.covariance = Ad * total.covariance * Ad.transpose() + next.covariance;
      total.T_A_B = total.T_A_B * next.T_A_B;
    }
    merged_rel = map::Edge{rel_ids.front(), a, b, total};
    result->relative_pose_edges_merged += static_cast<int64_t>(rel_ids.size());
  } else {
    for (const map::EdgeId& id : rel_ids) result->relative_pose_edges_dropped += id.valid() ? 1 : 0;
  }

  // Removing a vertex removes its edges (the links just merged, and any loop closure when those
  // vertices are not kept) and its observations.
  for (size_t i = 1; i + 1 < chain.size(); ++i) {
    for (const map::VisualFrame& f : map->vertex(chain[i]).frames) {
      for (const map::LandmarkId& l : f.landmark_ids) {
        if (!l.valid()) continue;
        ++result->observations_removed;
        touched->insert(l);
      }
    }
    for (const map::EdgeId& e : map->VertexEdges(chain[i])) {
      result->loop_closure_edges_removed += map->edge(e).type() == map::EdgeType::kLoopClosure ? 1 : 0;
    }
    LONGMAP_RETURN_IF_ERROR(map->RemoveVertex(chain[i]));
  }
  if (merged_imu) LONGMAP_RETURN_IF_ERROR(map->AddEdge(std::move(*merged_imu)));
  if (merged_rel) LONGMAP_RETURN_IF_ERROR(map->AddEdge(std::move(*merged_rel)));
  return core::Status::Ok();
}

// Rule 5 (keyframing.h): the fewest extra keyframes that give every protected landmark its
// minimum, by lazy greedy set cover. A dropped vertex's gain is the observations it would add
// towards unmet minimums, sum over l of min(its observations of l, deficit of l); ties go to the
// vertex farthest in time from the kept vertices of its mission (the widest baseline), then the
// earliest. Both keys only shrink as vertices are kept, so a popped stale key is an upper bound:
// recompute it, and take the vertex when it still beats the next key (Minoux's lazy greedy, exact
// greedy order). Greedy cover is within ln(n) of the optimum.
std::vector<map::VertexId> SelectSupportKeyframes(const map::Map& map, int min_observations,
                                                  const std::unordered_set<map::VertexId>& kept) {
  // Deficits of the protected landmarks.
  std::unordered_map<map::LandmarkId, int> deficit;
  for (const auto& [id, landmark] : map.landmarks()) {
    // A bad landmark is of no use to protect: on a 20 Hz session most are short tracks whose
    // four or five observers are consecutive frames, and protecting them kept every vertex.
    if (landmark.quality == map::LandmarkQuality::kBad) continue;
    if (static_cast<int>(landmark.observations.size()) < min_observations) continue;
    int kept_observations = 0;
    for (const map::Observation& o : landmark.observations) kept_observations += kept.count(o.vertex_id) ? 1 : 0;
    if (kept_observations < min_observations) deficit[id] = min_observations - kept_observations;
  }
  if (deficit.empty()) return {};

  // Kept times per mission, for the baseline tie-break.
  std::unordered_map<map::MissionId, std::set<core::TimeNs>> kept_times;
  for (const map::VertexId& v : kept) kept_times[map.vertex(v).mission_id].insert(map.vertex(v).t_ns);
  const auto gap_ns = [&](const map::VertexId& v) {
    const std::set<core::TimeNs>& times = kept_times[map.vertex(v).mission_id];
    const core::TimeNs t = map.vertex(v).t_ns;
    core::TimeNs gap = std::numeric_limits<core::TimeNs>::max();
    const auto after = times.lower_bound(t);
    if (after != times.end()) gap = std::min(gap, *after - t);
    if (after != times.begin()) gap = std::min(gap, t - *std::prev(after));
    return gap;
  };
  // The deficient landmarks each dropped vertex observes, with its observation count of each.
  std::unordered_map<map::VertexId, std::vector<std::pair<map::LandmarkId, int>>> candidates;
  for (const auto& [l, unused] : deficit) {
    for (const map::Observation& o : map.landmark(l).observations) {
      if (kept.count(o.vertex_id)) continue;
      auto& list = candidates[o.vertex_id];
      if (!list.empty() && list.back().first == l) ++list.back().second;
      else list.emplace_back(l, 1);
    }
  }
  const auto gain = [&](const map::VertexId& v) {
    int g = 0;
    for (const auto& [l, n] : candidates[v]) g += std::min(n, deficit[l]);
    return g;
  };
  struct Key {
    int gain;
    core::TimeNs gap_ns;
    core::TimeNs t_ns;
    map::VertexId id;
    // Max-heap order: larger gain, then larger gap, then earlier time, then smaller id.
    bool operator<(const Key& o) const {
      if (gain != o.gain) return gain < o.gain;
      if (gap_ns != o.gap_ns) return gap_ns < o.gap_ns;
      if (t_ns != o.t_ns) return t_ns > o.t_ns;
      return o.id < id;
    }
  };
  std::priority_queue<Key> heap;
  for (const auto& [v, unused] : candidates) heap.push({gain(v), gap_ns(v), map.vertex(v).t_ns, v});

  std::vector<map::VertexId> promoted;
  while (!heap.empty()) {
    Key top = heap.top();
    heap.pop();
    top.gain = gain(top.id);
    top.gap_ns = gap_ns(top.id);
    if (top.gain == 0) continue;
    if (!heap.empty() && top < heap.top()) {
      heap.push(top);
      continue;
    }
    for (const auto& [l, n] : candidates[top.id]) {
      int& d = deficit[l];
      d -= std::min(n, d);
    }
    kept_times[map.vertex(top.id).mission_id].insert(top.t_ns);
    promoted.push_back(top.id);
  }
  return promoted;
}

}  // namespace

core::Status KeyframingOptions::Validate() const {
  if (!(kf_distance_m > 0.0) || !std::isfinite(kf_distance_m)) {
    return core::InvalidArgument("kf_distance_m: expected > 0, got " + std::to_string(kf_distance_m));
  }
  if (!(kf_rotation_deg > 0.0) || !std::isfinite(kf_rotation_deg)) {
    return core::InvalidArgument("kf_rotation_deg: expected > 0, got " + std::to_string(kf_rotation_deg));
  }
  if (kf_every_nth < 1) {
    return core::InvalidArgument("kf_every_nth: expected >= 1, got " + std::to_string(kf_every_nth));
  }
  if (kf_min_landmark_observations < 0) {
    return core::InvalidArgument("kf_min_landmark_observations: expected >= 0, got " +
                                 std::to_string(kf_min_landmark_observations));
  }
  if (kf_min_shared_landmarks < 0) {
    return core::InvalidArgument("kf_min_shared_landmarks: expected >= 0, got " +
                                 std::to_string(kf_min_shared_landmarks));
  }
  return core::Status::Ok();
}

const char* KeyframeReasonName(KeyframeReason reason) {
  switch (reason) {
    case KeyframeReason::kFirst: return "first";
    case KeyframeReason::kEveryNth: return "every_nth";
    case KeyframeReason::kFewSharedLandmarks: return "few_shared_landmarks";
    case KeyframeReason::kDistance: return "distance";
    case KeyframeReason::kRotation: return "rotation";
    case KeyframeReason::kLoopClosure: return "loop_closure";
    case KeyframeReason::kLast: return "last";
    case KeyframeReason::kLandmarkSupport: return "landmark_support";
  }
  return "?";
}

std::vector<Keyframe> SelectKeyframesByRules(const map::Map& map, const map::MissionId& mission,
                                             const KeyframingOptions& options) {
  const std::vector<map::VertexId>& order = map.MissionVertices(mission);
  std::vector<Keyframe> keyframes;
  if (order.empty()) return keyframes;
  int dropped_since_keyframe = 0;
  std::unordered_set<map::LandmarkId> keyframe_landmarks;
  core::SE3 T_M_Ikf;
  auto insert = [&](const map::VertexId& id, KeyframeReason reason) {
    keyframes.push_back({id, reason});
    dropped_since_keyframe = 0;
    const std::vector<map::LandmarkId> seen = map.LandmarksSeenBy(id);
    keyframe_landmarks = std::unordered_set<map::LandmarkId>(seen.begin(), seen.end());
    T_M_Ikf = map.vertex(id).T_M_I;
  };
  insert(order.front(), KeyframeReason::kFirst);
  const double rotation_threshold_rad = options.kf_rotation_deg * kDegToRad;
  for (size_t i = 1; i < order.size(); ++i) {
    const map::VertexId& id = order[i];
    if (dropped_since_keyframe >= options.kf_every_nth) {
      insert(id, KeyframeReason::kEveryNth);
      continue;
    }
    int shared = 0;
    for (const map::LandmarkId& l : map.LandmarksSeenBy(id)) shared += static_cast<int>(keyframe_landmarks.count(l));
    if (shared < options.kf_min_shared_landmarks) {
      insert(id, KeyframeReason::kFewSharedLandmarks);
      continue;
    }
    if (options.keep_loop_closure_vertices && HasLoopClosure(map, id)) {
      insert(id, KeyframeReason::kLoopClosure);
      continue;
    }
    const core::SE3 T_Ikf_I = T_M_Ikf.Inverse() * map.vertex(id).T_M_I;
    if (T_Ikf_I.t().norm() >= options.kf_distance_m) {
      insert(id, KeyframeReason::kDistance);
      continue;
    }
    if (core::AngularDistance(Eigen::Quaterniond::Identity(), T_Ikf_I.q()) >= rotation_threshold_rad) {
      insert(id, KeyframeReason::kRotation);
      continue;
    }
    if (i + 1 == order.size()) {
      insert(id, KeyframeReason::kLast);
      continue;
    }
    ++dropped_since_keyframe;
  }
  return keyframes;
}

std::unordered_map<map::MissionId, std::vector<Keyframe>> SelectAllKeyframes(const map::Map& map,
                                                                             const KeyframingOptions& options) {
  std::unordered_map<map::MissionId, std::vector<Keyframe>> selection;
  std::unordered_set<map::VertexId> kept;
  for (const map::MissionId& mission : map.mission_ids()) {
    std::vector<Keyframe>& keyframes = selection[mission] = SelectKeyframesByRules(map, mission, options);
    for (const Keyframe& k : keyframes) kept.insert(k.id);
  }
  if (options.kf_min_landmark_observations == 0) return selection;

  const std::vector<map::VertexId> promoted =
      SelectSupportKeyframes(map, options.kf_min_landmark_observations, kept);
  for (const map::VertexId& v : promoted) {
    selection[map.vertex(v).mission_id].push_back({v, KeyframeReason::kLandmarkSupport});
  }
  for (auto& [mission, keyframes] : selection) {
    std::sort(keyframes.begin(), keyframes.end(), [&map](const Keyframe& a, const Keyframe& b) {
      return map.vertex(a.id).t_ns < map.vertex(b.id).t_ns;
    });
  }
  return selection;
}

std::vector<Keyframe> SelectKeyframes(const map::Map& map, const map::MissionId& mission,
                                      const KeyframingOptions& options) {
  return SelectAllKeyframes(map, options)[mission];
}

core::Expected<KeyframingResult> KeyframeMap(map::Map* map, const KeyframingOptions& options,
                                             core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  KeyframingResult result;
  result.vertices_before = static_cast<int64_t>(map->num_vertices());
  result.observations_before = static_cast<int64_t>(map->num_observations());
  const std::unordered_map<map::MissionId, std::vector<Keyframe>> selection = SelectAllKeyframes(*map, options);
  std::unordered_set<map::LandmarkId> touched;
  for (const map::MissionId& mission : map->mission_ids()) {
    const std::vector<Keyframe>& keyframes = selection.at(mission);
    for (const Keyframe& k : keyframes) result.support_keyframes += k.reason == KeyframeReason::kLandmarkSupport;
    for (size_t k = 0; k + 1 < keyframes.size(); ++k) {
      LONGMAP_RETURN_IF_ERROR(MergeRun(map, keyframes[k].id, keyframes[k + 1].id, &result, &touched));
      if (progress != nullptr) progress->Update(static_cast<int64_t>(result.vertices_before - map->num_vertices()));
    }
  }
  // Orphans: landmarks whose every observer was dropped.
  for (const map::LandmarkId& l : touched) {
    if (map->landmark(l).observations.empty()) {
      LONGMAP_RETURN_IF_ERROR(map->RemoveLandmark(l));
      ++result.landmarks_removed;
    }
  }
  result.vertices_after = static_cast<int64_t>(map->num_vertices());
  result.observations_after = static_cast<int64_t>(map->num_observations());
  return result;
}

}  // namespace longmap::keyframing
