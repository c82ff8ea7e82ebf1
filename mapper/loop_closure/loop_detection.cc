#include "mapper/loop_closure/loop_detection.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "shared/core/text.h"
#include "shared/core/time.h"

namespace longmap::loop_closure {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Unordered vertex pair, for "already joined".
std::pair<map::VertexId, map::VertexId> PairKey(const map::VertexId& a, const map::VertexId& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

struct LandmarkMatchHash {
  size_t operator()(const LandmarkMatch& m) const noexcept {
    return std::hash<map::LandmarkId>()(m.query) * 31 + std::hash<map::LandmarkId>()(m.matched);
  }
};

}  // namespace

core::Status LoopDetectionOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(database.Validate());
  LONGMAP_RETURN_IF_ERROR(query.Validate());
  auto fail = [](const std::string& key, const std::string& value, const std::string& expected) {
    return core::InvalidArgument("loop detection: " + key + " " + value + ": expected " + expected);
  };
  if (!(min_time_separation_s >= 0.0)) {
    return fail("min_time_separation_s", core::FormatDouble(min_time_separation_s), ">= 0");
  }
  if (vertex_stride < 1) return fail("vertex_stride", std::to_string(vertex_stride), ">= 1");
  if (edge_min_inliers < 3) return fail("edge_min_inliers", std::to_string(edge_min_inliers), ">= 3");
  if (!(edge_min_inlier_ratio >= 0.0 && edge_min_inlier_ratio <= 1.0)) {
    return fail("edge_min_inlier_ratio", core::FormatDouble(edge_min_inlier_ratio), "in [0, 1]");
  }
  if (!(edge_floor_translation_sigma_m > 0.0)) {
    return fail("edge_floor_translation_sigma_m", core::FormatDouble(edge_floor_translation_sigma_m), "> 0");
  }
  if (!(edge_floor_rotation_sigma_deg > 0.0)) {
    return fail("edge_floor_rotation_sigma_deg", core::FormatDouble(edge_floor_rotation_sigma_deg), "> 0");
  }
  if (!(switch_variance > 0.0)) return fail("switch_variance", core::FormatDouble(switch_variance), "> 0");
  return core::Status::Ok();
}

core::Expected<LoopDetectionResult> DetectLoopClosures(const map::Map& map,
                                                       const LoopDetectionOptions& options,
                                                       const loc::DescriptorProjection* projection,
                                                       core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::vector<map::MissionId> missions;
  for (const map::MissionId& id : map.mission_ids()) {
    if (map.num_missions() == 1 || map.mission(id).base_frame_known) missions.push_back(id);
  }
  if (missions.empty()) {
    return core::FailedPrecondition("loop detection: no mission has a known base frame (run align first)");
  }
  loc::DescriptorProjection trained;
  if (projection == nullptr) {
    LONGMAP_ASSIGN_OR_RETURN(trained, LoadOrTrainProjection(map, ""));
    projection = &trained;
  }
  LONGMAP_ASSIGN_OR_RETURN(PlaceDatabase database,
                           PlaceDatabase::Build(map, missions, *projection, options.database));

  // Keyframes are grouped by mission in time order: each mission is one index range.
  std::unordered_map<map::MissionId, std::pair<size_t, size_t>> mission_range;
  {
    size_t begin = 0;
    for (const map::MissionId& id : missions) {
      const size_t end = begin + map.MissionVertices(id).size();
      mission_range[id] = {begin, end};
      begin = end;
    }
  }
  std::set<std::pair<map::VertexId, map::VertexId>> joined;
  for (const auto& [id, edge] : map.edges()) {
    if (edge.type() == map::EdgeType::kLoopClosure) joined.insert(PairKey(edge.from, edge.to));
  }
  core::Vector6d floor_sigmas;
  floor_sigmas << Eigen::Vector3d::Constant(options.edge_floor_translation_sigma_m),
      Eigen::Vector3d::Constant(options.edge_floor_rotation_sigma_deg * kDegToRad);
  const core::Matrix6d floor = floor_sigmas.cwiseAbs2().asDiagonal();
  const core::TimeNs separation_ns = core::SecondsToNs(options.min_time_separation_s);

  LoopDetectionResult result;
  std::unordered_set<LandmarkMatch, LandmarkMatchHash> seen_matches;
  std::vector<uint8_t> excluded(database.num_keyframes(), 0);
  std::unordered_map<uint32_t, int> votes;
  for (const map::MissionId& mission_id : missions) {
    const std::vector<map::VertexId>& vertices = map.MissionVertices(mission_id);
    const auto [own_begin, own_end] = mission_range.at(mission_id);
    const map::Mission& mission = map.mission(mission_id);
    for (size_t i = 0; i < vertices.size(); i += static_cast<size_t>(options.vertex_stride)) {
      const map::Vertex& query_vertex = map.vertex(vertices[i]);
      // Exclusions: other missions (without across_missions), the own mission entirely (without
      // within_missions) or its keyframes within the time separation.
      std::fill(excluded.begin(), excluded.end(), options.across_missions ? 0 : 1);
      for (size_t f = own_begin; f < own_end; ++f) {
        const core::TimeNs dt_ns = map.vertex(database.keyframe_vertices()[f]).t_ns - query_vertex.t_ns;
        excluded[f] = !options.within_missions || std::llabs(dt_ns) < separation_ns ? 1 : 0;
      }
      for (int c = 0; c < static_cast<int>(mission.rig.cameras.size()); ++c) {
        ++result.queried_frames;
        if (progress != nullptr) progress->Add();
        const loc::LocalizationResult localized =
            database.Query(map, vertices[i], c, excluded, options.query);
        if (!localized.localized()) continue;
        ++result.localized_frames;
        const map::VisualFrame& frame = query_vertex.frames[c];
        votes.clear();
        for (const loc::Correspondence& inlier : localized.inliers) {
          const map::LandmarkId& own = frame.landmark_ids[inlier.query];
          const map::LandmarkId& matched = database.landmark_ids()[inlier.landmark];
          if (own.valid() && own != matched) {
            const LandmarkMatch match{own, matched};
            if (seen_matches.insert(match).second) result.landmark_matches.push_back(match);
          }
          for (uint32_t keyframe : database.KeyframesSeeing(inlier.landmark)) {
            if (!excluded[keyframe]) ++votes[keyframe];
          }
        }
        if (static_cast<int>(localized.inliers.size()) < options.edge_min_inliers ||
            localized.inlier_ratio < options.edge_min_inlier_ratio || votes.empty()) {
          continue;
        }
        // The database vertex sharing most inlier landmarks; ties to the smaller keyframe index.
        uint32_t best = 0;
        int best_votes = -1;
        for (const auto& [keyframe, count] : votes) {
          if (count > best_votes || (count == best_votes && keyframe < best)) {
            best = keyframe;
            best_votes = count;
          }
        }
        const map::VertexId& from = database.keyframe_vertices()[best];
        if (!joined.insert(PairKey(from, vertices[i])).second) continue;
        LoopCandidate loop;
        loop.from = from;
        loop.to = vertices[i];
        loop.T_A_B = map.T_G_I(from).Inverse() * *localized.T_G_I;
        loop.covariance = *localized.covariance_I + floor;
        loop.covariance = 0.5 * (loop.covariance + loop.covariance.transpose()).eval();
        loop.inliers = static_cast<int>(localized.inliers.size());
        loop.inlier_ratio = localized.inlier_ratio;
        result.loops.push_back(loop);
      }
    }
  }
  return result;
}

core::Expected<std::vector<map::EdgeId>> AddLoopClosureEdges(const LoopDetectionResult& detection,
                                                             const LoopDetectionOptions& options,
                                                             map::IdGenerator* ids, map::Map* map) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::vector<map::EdgeId> added;
  for (const LoopCandidate& loop : detection.loops) {
    map::LoopClosureEdge data;
    data.T_A_B = loop.T_A_B;
    data.covariance = loop.covariance;
    data.switch_variable = 1.0;
    data.switch_variance = options.switch_variance;
    map::Edge edge{ids->Next<map::EdgeId>(), loop.from, loop.to, data};
    const map::EdgeId id = edge.id;
    const core::Status status = map->AddEdge(std::move(edge));
    if (!status.ok()) {
      for (const map::EdgeId& e : added) LONGMAP_CHECK(map->RemoveEdge(e).ok(), "removing an edge just added");
      return status.WithContext("adding a loop-closure edge");
    }
    added.push_back(id);
  }
  return added;
}

}  // namespace longmap::loop_closure
