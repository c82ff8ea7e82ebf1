#include "shared/map/map.h"

#include <algorithm>
#include <unordered_set>

namespace longmap::map {
namespace {

std::string ObservationText(const Observation& o) {
  return "vertex " + o.vertex_id.Hex() + " camera " + std::to_string(o.camera_index) +
         " keypoint " + std::to_string(o.keypoint_index);
}

}  // namespace

const char* EdgeTypeName(EdgeType type) {
  switch (type) {
    case EdgeType::kImu: return "imu";
    case EdgeType::kRelativePose: return "relative_pose";
    case EdgeType::kLoopClosure: return "loop_closure";
  }
  return "?";
}

const char* LandmarkQualityName(LandmarkQuality quality) {
  switch (quality) {
    case LandmarkQuality::kUnknown: return "unknown";
    case LandmarkQuality::kBad: return "bad";
    case LandmarkQuality::kGood: return "good";
  }
  return "?";
}

// --- missions -------------------------------------------------------------------------------------

core::Status Map::AddMission(Mission mission) {
  if (!mission.id.valid()) return core::InvalidArgument("mission with an invalid id");
  if (HasMission(mission.id)) {
    return core::InvalidArgument("duplicate mission id " + mission.id.Hex());
  }
  const MissionId id = mission.id;
  missions_.emplace(id, std::move(mission));
  mission_order_.push_back(id);
  mission_vertices_[id];
  return core::Status::Ok();
}

const Mission& Map::mission(const MissionId& id) const {
  const auto it = missions_.find(id);
  LONGMAP_CHECK(it != missions_.end(), "no mission " + id.Hex());
  return it->second;
}

Mission& Map::MutableMission(const MissionId& id) {
  const auto it = missions_.find(id);
  LONGMAP_CHECK(it != missions_.end(), "no mission " + id.Hex());
  return it->second;
}

core::Status Map::RemoveMission(const MissionId& id) {
  if (!HasMission(id)) return core::NotFound("no mission " + id.Hex());
  const std::vector<VertexId> vertex_ids = MissionVertices(id);
  for (const VertexId& v : vertex_ids) LONGMAP_RETURN_IF_ERROR(RemoveVertex(v));
  std::vector<LandmarkId> landmark_ids;
  for (const auto& [landmark_id, landmark] : landmarks_) {
    if (landmark.mission_id == id) landmark_ids.push_back(landmark_id);
  }
  for (const LandmarkId& l : landmark_ids) LONGMAP_RETURN_IF_ERROR(RemoveLandmark(l));
  missions_.erase(id);
  mission_vertices_.erase(id);
  mission_order_.erase(std::find(mission_order_.begin(), mission_order_.end(), id));
  return core::Status::Ok();
}

// --- vertices -------------------------------------------------------------------------------------

core::Status Map::AddVertex(Vertex vertex) {
  const std::string what = "vertex " + vertex.id.Hex();
  if (!vertex.id.valid()) return core::InvalidArgument("vertex with an invalid id");
  if (HasVertex(vertex.id)) return core::InvalidArgument("duplicate " + what);
  const auto mission_it = missions_.find(vertex.mission_id);
  if (mission_it == missions_.end()) {
    return core::InvalidArgument(what + ": no mission " + vertex.mission_id.Hex());
  }
  if (vertex.frames.size() != mission_it->second.rig.cameras.size()) {
    return core::InvalidArgument(what + ": " + std::to_string(vertex.frames.size()) +
                                 " frames, but the rig has " +
                                 std::to_string(mission_it->second.rig.cameras.size()) + " cameras");
  }
  for (size_t c = 0; c < vertex.frames.size(); ++c) {
    const VisualFrame& f = vertex.frames[c];
    if (f.descriptors.size() != f.size() * kDescriptorBytes || f.track_ids.size() != f.size() ||
        f.landmark_ids.size() != f.size()) {
      return core::InvalidArgument(what + " camera " + std::to_string(c) +
                                   ": keypoint, descriptor, track and landmark counts disagree");
    }
  }
  // One hash lookup per observation: the landmarks found while validating get the backlinks.
  std::vector<Landmark*> observed;
  for (size_t c = 0; c < vertex.frames.size(); ++c) {
    for (const LandmarkId& l : vertex.frames[c].landmark_ids) {
      if (!l.valid()) continue;
      const auto it = landmarks_.find(l);
      if (it == landmarks_.end()) {
        return core::InvalidArgument(what + " camera " + std::to_string(c) +
                                     ": observes missing landmark " + l.Hex());
      }
      observed.push_back(&it->second);
    }
  }
  // Time order: insert at the position of t_ns; appending, the common case, skips the search.
  std::vector<VertexId>& order = mission_vertices_[vertex.mission_id];
  const bool append = order.empty() || vertices_.at(order.back()).t_ns < vertex.t_ns;
  const auto pos = append ? order.end()
                          : std::lower_bound(order.begin(), order.end(), vertex.t_ns,
                                             [this](const VertexId& v, core::TimeNs t) {
                                               return vertices_.at(v).t_ns < t;
                                             });
  if (pos != order.end() && vertices_.at(*pos).t_ns == vertex.t_ns) {
    return core::InvalidArgument(what + ": mission " + vertex.mission_id.Hex() +
                                 " already has a vertex at t_ns " + std::to_string(vertex.t_ns));
  }
  const VertexId id = vertex.id;
  order.insert(pos, id);
  const Vertex& stored = vertices_.emplace(id, std::move(vertex)).first->second;
  vertex_edges_[id];
  size_t next = 0;
  for (size_t c = 0; c < stored.frames.size(); ++c) {
    const VisualFrame& f = stored.frames[c];
    for (size_t k = 0; k < f.size(); ++k) {
      if (!f.landmark_ids[k].valid()) continue;
      observed[next++]->observations.push_back({id, static_cast<int>(c), static_cast<int>(k)});
    }
  }
  num_observations_ += observed.size();
  return core::Status::Ok();
}

const Vertex& Map::vertex(const VertexId& id) const {
  const auto it = vertices_.find(id);
  LONGMAP_CHECK(it != vertices_.end(), "no vertex " + id.Hex());
  return it->second;
}

Vertex& Map::MutableVertex(const VertexId& id) {
  const auto it = vertices_.find(id);
  LONGMAP_CHECK(it != vertices_.end(), "no vertex " + id.Hex());
  return it->second;
}

const std::vector<VertexId>& Map::MissionVertices(const MissionId& id) const {
  const auto it = mission_vertices_.find(id);
  LONGMAP_CHECK(it != mission_vertices_.end(), "no mission " + id.Hex());
  return it->second;
}

VertexId Map::NextVertex(const VertexId& id) const {
  const Vertex& v = vertex(id);
  const std::vector<VertexId>& order = MissionVertices(v.mission_id);
  const auto pos = std::upper_bound(order.begin(), order.end(), v.t_ns,
                                    [this](core::TimeNs t, const VertexId& other) {
                                      return t < vertices_.at(other).t_ns;
                                    });
  return pos == order.end() ? VertexId() : *pos;
}

VertexId Map::PreviousVertex(const VertexId& id) const {
  const Vertex& v = vertex(id);
  const std::vector<VertexId>& order = MissionVertices(v.mission_id);
  const auto pos = std::lower_bound(order.begin(), order.end(), v.t_ns,
                                    [this](const VertexId& other, core::TimeNs t) {
                                      return vertices_.at(other).t_ns < t;
                                    });
  return pos == order.begin() ? VertexId() : *(pos - 1);
}

core::Status Map::RemoveVertex(const VertexId& id) {
  const auto it = vertices_.find(id);
  if (it == vertices_.end()) return core::NotFound("no vertex " + id.Hex());
  const Vertex& v = it->second;
  for (size_t c = 0; c < v.frames.size(); ++c) {
    const VisualFrame& f = v.frames[c];
    for (size_t k = 0; k < f.size(); ++k) {
      if (!f.landmark_ids[k].valid()) continue;
      const auto lm = landmarks_.find(f.landmark_ids[k]);
      if (lm == landmarks_.end()) continue;  // a dangling link: nothing to unlink
      EraseBacklink(&lm->second, {id, static_cast<int>(c), static_cast<int>(k)});
      --num_observations_;
    }
  }
  const std::vector<EdgeId> edge_ids = vertex_edges_[id];
  for (const EdgeId& e : edge_ids) LONGMAP_RETURN_IF_ERROR(RemoveEdge(e));
  std::vector<VertexId>& order = mission_vertices_[v.mission_id];
  order.erase(std::find(order.begin(), order.end(), id));
  vertex_edges_.erase(id);
  vertices_.erase(it);
  return core::Status::Ok();
}

// --- landmarks ------------------------------------------------------------------------------------

core::Status Map::AddLandmark(Landmark landmark) {
  if (!landmark.id.valid()) return core::InvalidArgument("landmark with an invalid id");
  const std::string what = "landmark " + landmark.id.Hex();
  if (HasLandmark(landmark.id)) return core::InvalidArgument("duplicate " + what);
  if (!HasMission(landmark.mission_id)) {
    return core::InvalidArgument(what + ": no mission " + landmark.mission_id.Hex());
  }
  if (!landmark.observations.empty()) {
    return core::InvalidArgument(what + ": observations are added with AddObservation");
  }
  const LandmarkId id = landmark.id;
  landmarks_.emplace(id, std::move(landmark));
  return core::Status::Ok();
}

const Landmark& Map::landmark(const LandmarkId& id) const {
  const auto it = landmarks_.find(id);
  LONGMAP_CHECK(it != landmarks_.end(), "no landmark " + id.Hex());
  return it->second;
}

Landmark& Map::MutableLandmark(const LandmarkId& id) {
  const auto it = landmarks_.find(id);
  LONGMAP_CHECK(it != landmarks_.end(), "no landmark " + id.Hex());
  return it->second;
}

core::Status Map::RemoveLandmark(const LandmarkId& id) {
  const auto it = landmarks_.find(id);
  if (it == landmarks_.end()) return core::NotFound("no landmark " + id.Hex());
  for (const Observation& o : it->second.observations) {
    const auto v = vertices_.find(o.vertex_id);
    if (v == vertices_.end()) continue;
    v->second.frames[o.camera_index].landmark_ids[o.keypoint_index] = LandmarkId();
    --num_observations_;
  }
  landmarks_.erase(it);
  return core::Status::Ok();
}

core::Status Map::CheckKeypoint(const Observation& o) const {
  const auto v = vertices_.find(o.vertex_id);
  if (v == vertices_.end()) return core::NotFound("no vertex " + o.vertex_id.Hex());
  if (o.camera_index < 0 || o.camera_index >= static_cast<int>(v->second.frames.size()) ||
      o.keypoint_index < 0 ||
      o.keypoint_index >= static_cast<int>(v->second.frames[o.camera_index].size())) {
    return core::InvalidArgument(ObservationText(o) + ": index out of range");
  }
  return core::Status::Ok();
}

core::Status Map::AddObservation(const LandmarkId& landmark_id, const Observation& o) {
  const auto lm = landmarks_.find(landmark_id);
  if (lm == landmarks_.end()) return core::NotFound("no landmark " + landmark_id.Hex());
  LONGMAP_RETURN_IF_ERROR(CheckKeypoint(o));
  LandmarkId& link = vertices_.at(o.vertex_id).frames[o.camera_index].landmark_ids[o.keypoint_index];
  if (link.valid()) {
    return core::FailedPrecondition(ObservationText(o) + " already observes landmark " + link.Hex());
  }
  link = landmark_id;
  lm->second.observations.push_back(o);
  ++num_observations_;
  return core::Status::Ok();
}

core::Status Map::RemoveObservation(const Observation& o) {
  LONGMAP_RETURN_IF_ERROR(CheckKeypoint(o));
  LandmarkId& link = vertices_.at(o.vertex_id).frames[o.camera_index].landmark_ids[o.keypoint_index];
  if (!link.valid()) return core::FailedPrecondition(ObservationText(o) + " observes no landmark");
  const auto lm = landmarks_.find(link);
  if (lm != landmarks_.end()) EraseBacklink(&lm->second, o);
  link = LandmarkId();
  --num_observations_;
  return core::Status::Ok();
}

void Map::EraseBacklink(Landmark* landmark, const Observation& o) {
  auto& obs = landmark->observations;
  const auto it = std::find(obs.begin(), obs.end(), o);
  if (it == obs.end()) return;
  *it = obs.back();  // order is unspecified: swap-remove keeps this O(observers)
  obs.pop_back();
}

// --- edges ----------------------------------------------------------------------------------------

core::Status Map::AddEdge(Edge edge) {
  if (!edge.id.valid()) return core::InvalidArgument("edge with an invalid id");
  const std::string what = "edge " + edge.id.Hex();
  if (HasEdge(edge.id)) return core::InvalidArgument("duplicate " + what);
  if (!HasVertex(edge.from)) return core::InvalidArgument(what + ": no from vertex " + edge.from.Hex());
  if (!HasVertex(edge.to)) return core::InvalidArgument(what + ": no to vertex " + edge.to.Hex());
  if (edge.from == edge.to) return core::InvalidArgument(what + ": from == to");
  const EdgeId id = edge.id;
  vertex_edges_[edge.from].push_back(id);
  vertex_edges_[edge.to].push_back(id);
  edges_.emplace(id, std::move(edge));
  return core::Status::Ok();
}

const Edge& Map::edge(const EdgeId& id) const {
  const auto it = edges_.find(id);
  LONGMAP_CHECK(it != edges_.end(), "no edge " + id.Hex());
  return it->second;
}

Edge& Map::MutableEdge(const EdgeId& id) {
  const auto it = edges_.find(id);
  LONGMAP_CHECK(it != edges_.end(), "no edge " + id.Hex());
  return it->second;
}

core::Status Map::RemoveEdge(const EdgeId& id) {
  const auto it = edges_.find(id);
  if (it == edges_.end()) return core::NotFound("no edge " + id.Hex());
  for (const VertexId& v : {it->second.from, it->second.to}) {
    std::vector<EdgeId>& list = vertex_edges_[v];
    list.erase(std::remove(list.begin(), list.end(), id), list.end());
  }
  edges_.erase(it);
  return core::Status::Ok();
}

const std::vector<EdgeId>& Map::VertexEdges(const VertexId& id) const {
  const auto it = vertex_edges_.find(id);
  LONGMAP_CHECK(it != vertex_edges_.end(), "no vertex " + id.Hex());
  return it->second;
}

EdgeId Map::FindEdge(const VertexId& from, const VertexId& to, EdgeType type) const {
  for (const EdgeId& e : VertexEdges(from)) {
    const Edge& edge = edges_.at(e);
    if (edge.from == from && edge.to == to && edge.type() == type) return e;
  }
  return EdgeId();
}

// --- queries --------------------------------------------------------------------------------------

std::vector<LandmarkId> Map::LandmarksSeenBy(const VertexId& id) const {
  std::vector<LandmarkId> result;
  std::unordered_set<LandmarkId> seen;
  for (const VisualFrame& f : vertex(id).frames) {
    for (const LandmarkId& l : f.landmark_ids) {
      if (l.valid() && seen.insert(l).second) result.push_back(l);
    }
  }
  return result;
}

std::vector<VertexId> Map::VerticesSeeing(const LandmarkId& id) const {
  std::vector<VertexId> result;
  for (const Observation& o : landmark(id).observations) {
    if (std::find(result.begin(), result.end(), o.vertex_id) == result.end()) {
      result.push_back(o.vertex_id);
    }
  }
  return result;
}

int Map::CommonLandmarkCount(const VertexId& a, const VertexId& b) const {
  const std::vector<LandmarkId> seen_a = LandmarksSeenBy(a);
  const std::unordered_set<LandmarkId> set_a(seen_a.begin(), seen_a.end());
  int count = 0;
  for (const LandmarkId& l : LandmarksSeenBy(b)) count += static_cast<int>(set_a.count(l));
  return count;
}

std::unordered_map<VertexId, int> Map::Covisibility(const VertexId& id) const {
  std::unordered_map<VertexId, int> counts;
  for (const LandmarkId& l : LandmarksSeenBy(id)) {
    for (const VertexId& other : VerticesSeeing(l)) {
      if (other != id) ++counts[other];
    }
  }
  return counts;
}

core::SE3 Map::T_G_I(const VertexId& id) const {
  const Vertex& v = vertex(id);
  return mission(v.mission_id).T_G_M * v.T_M_I;
}

core::SE3 Map::T_G_C(const VertexId& id, int camera_index) const {
  const Vertex& v = vertex(id);
  const Mission& m = mission(v.mission_id);
  LONGMAP_CHECK(camera_index >= 0 && camera_index < static_cast<int>(m.rig.cameras.size()),
                "camera index out of range");
  return m.T_G_M * v.T_M_I * m.rig.cameras[camera_index].T_I_C;
}

Eigen::Vector3d Map::LandmarkPositionInGlobal(const LandmarkId& id) const {
  const Landmark& l = landmark(id);
  return mission(l.mission_id).T_G_M * l.p_M;
}

void Map::Reserve(size_t vertices, size_t landmarks, size_t edges) {
  vertices_.reserve(vertices);
  vertex_edges_.reserve(vertices);
  landmarks_.reserve(landmarks);
  edges_.reserve(edges);
}

}  // namespace longmap::map
