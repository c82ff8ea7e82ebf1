#pragma once

// The multi-session visual-inertial map: one owner (this class) for every mission, vertex, edge
// and landmark, which refer to each other by id. It holds data, keeps its indices and the two
// halves of the observation relation in step, and answers queries; algorithms live in mapper/,
// storage in storage.h, the full consistency check in consistency.h (COLMAP's Reconstruction vs
// its controllers).
//
// Mutators that take data from outside (files, other maps) return a Status and leave the map
// unchanged on error. The Mutable* accessors are for changing poses, biases, positions and
// quality; the observation links change only through AddObservation / RemoveObservation.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/map/edge.h"
#include "shared/map/id.h"
#include "shared/map/landmark.h"
#include "shared/map/mission.h"
#include "shared/map/vertex.h"

namespace longmap::map {

class Map {
 public:
  // --- missions ---------------------------------------------------------------------------------
  // Fails on an invalid or duplicate id.
  core::Status AddMission(Mission mission);
  bool HasMission(const MissionId& id) const { return missions_.count(id) != 0; }
  const Mission& mission(const MissionId& id) const;  // CHECKs that it exists
  Mission& MutableMission(const MissionId& id);
  // In the order they were added (the order `stats` and `join` report them in).
  const std::vector<MissionId>& mission_ids() const { return mission_order_; }
  // Removes the mission with its vertices, their edges and observations, and its landmarks.
  core::Status RemoveMission(const MissionId& id);

  // --- vertices ---------------------------------------------------------------------------------
  // The mission must exist, the frame count must equal its rig's camera count, the per-keypoint
  // vectors must agree in size, and no other vertex of the mission may have the same t_ns. Valid
  // landmark ids in the frames become observations (the landmarks must exist).
  core::Status AddVertex(Vertex vertex);
  bool HasVertex(const VertexId& id) const { return vertices_.count(id) != 0; }
  const Vertex& vertex(const VertexId& id) const;
  Vertex& MutableVertex(const VertexId& id);
  // The mission's vertices in increasing t_ns.
  const std::vector<VertexId>& MissionVertices(const MissionId& id) const;
  // The vertex after / before `id` in its mission, or an invalid id.
  VertexId NextVertex(const VertexId& id) const;
  VertexId PreviousVertex(const VertexId& id) const;
  // Removes the vertex, its observations (landmarks stay, with fewer observers) and its edges.
  core::Status RemoveVertex(const VertexId& id);

  // --- landmarks --------------------------------------------------------------------------------
  // The mission must exist; `landmark.observations` must be empty (observations are added with
  // AddObservation or through AddVertex).
  core::Status AddLandmark(Landmark landmark);
  bool HasLandmark(const LandmarkId& id) const { return landmarks_.count(id) != 0; }
  const Landmark& landmark(const LandmarkId& id) const;
  Landmark& MutableLandmark(const LandmarkId& id);
  // Removes the landmark and unlinks every keypoint that observed it.
  core::Status RemoveLandmark(const LandmarkId& id);

  // Links keypoint (vertex, camera, keypoint) to the landmark: fails if either does not exist, the
  // indices are out of range or the keypoint already observes a landmark.
  core::Status AddObservation(const LandmarkId& landmark_id, const Observation& observation);
  // Unlinks the keypoint from its landmark (fails if it observes none).
  core::Status RemoveObservation(const Observation& observation);

  // --- edges ------------------------------------------------------------------------------------
  // Both vertices must exist and differ. Whether they are consecutive is CheckConsistency's job.
  core::Status AddEdge(Edge edge);
  bool HasEdge(const EdgeId& id) const { return edges_.count(id) != 0; }
  const Edge& edge(const EdgeId& id) const;
  Edge& MutableEdge(const EdgeId& id);
  core::Status RemoveEdge(const EdgeId& id);
  // Edges that start or end at the vertex.
  const std::vector<EdgeId>& VertexEdges(const VertexId& id) const;
  // The edge of `type` from `from` to `to`, or an invalid id.
  EdgeId FindEdge(const VertexId& from, const VertexId& to, EdgeType type) const;

  // --- queries ----------------------------------------------------------------------------------
  // Distinct landmarks a vertex observes (any camera), in keypoint order.
  std::vector<LandmarkId> LandmarksSeenBy(const VertexId& id) const;
  // Distinct vertices observing a landmark.
  std::vector<VertexId> VerticesSeeing(const LandmarkId& id) const;
  // Number of distinct landmarks both vertices observe.
  int CommonLandmarkCount(const VertexId& a, const VertexId& b) const;
  // For every other vertex sharing a landmark with `id`: how many distinct landmarks they share.
  std::unordered_map<VertexId, int> Covisibility(const VertexId& id) const;

  core::SE3 T_G_I(const VertexId& id) const;
  // T_G_C of camera `camera_index` of the vertex: T_G_M * T_M_I * T_I_C.
  core::SE3 T_G_C(const VertexId& id, int camera_index) const;
  Eigen::Vector3d LandmarkPositionInGlobal(const LandmarkId& id) const;

  size_t num_missions() const { return missions_.size(); }
  size_t num_vertices() const { return vertices_.size(); }
  size_t num_landmarks() const { return landmarks_.size(); }
  size_t num_edges() const { return edges_.size(); }
  size_t num_observations() const { return num_observations_; }

  // Iteration (unordered; use mission_ids() + MissionVertices() for a deterministic order).
  const std::unordered_map<MissionId, Mission>& missions() const { return missions_; }
  const std::unordered_map<VertexId, Vertex>& vertices() const { return vertices_; }
  const std::unordered_map<LandmarkId, Landmark>& landmarks() const { return landmarks_; }
  const std::unordered_map<EdgeId, Edge>& edges() const { return edges_; }

  // Pre-sizes the hash tables before a large load.
  void Reserve(size_t vertices, size_t landmarks, size_t edges);

 private:
  core::Status CheckKeypoint(const Observation& observation) const;
  static void EraseBacklink(Landmark* landmark, const Observation& observation);

  std::unordered_map<MissionId, Mission> missions_;
  std::vector<MissionId> mission_order_;
  std::unordered_map<VertexId, Vertex> vertices_;
  std::unordered_map<LandmarkId, Landmark> landmarks_;
  std::unordered_map<EdgeId, Edge> edges_;
  // Derived indices, kept in step by the mutators.
  std::unordered_map<MissionId, std::vector<VertexId>> mission_vertices_;  // increasing t_ns
  std::unordered_map<VertexId, std::vector<EdgeId>> vertex_edges_;
  size_t num_observations_ = 0;
};

}  // namespace longmap::map
