#include "mapper/posegraph/map_pose_graph.h"

#include <algorithm>
#include <string>
#include <unordered_map>
#include <variant>

#include <Eigen/Cholesky>

#include "shared/core/text.h"

namespace longmap::posegraph {

core::Status MapPoseGraphOptions::Validate() const {
  if (!(imu_odometry_translation_sigma_m > 0.0)) {
    return core::InvalidArgument("imu_odometry_translation_sigma_m " +
                                 core::FormatDouble(imu_odometry_translation_sigma_m) +
                                 ": expected > 0");
  }
  if (!(imu_odometry_rotation_sigma_rad > 0.0)) {
    return core::InvalidArgument("imu_odometry_rotation_sigma_rad " +
                                 core::FormatDouble(imu_odometry_rotation_sigma_rad) +
                                 ": expected > 0");
  }
  return core::Status::Ok();
}

namespace {

core::Expected<core::Matrix6d> Information(const core::Matrix6d& covariance,
                                           const map::EdgeId& id) {
  const bool symmetric = (covariance - covariance.transpose()).cwiseAbs().maxCoeff() <=
                         1e-12 * std::max(1.0, covariance.cwiseAbs().maxCoeff());
  const Eigen::LLT<core::Matrix6d> llt(covariance);
  if (!covariance.allFinite() || !symmetric || llt.info() != Eigen::Success) {
    return core::InvalidArgument("edge " + id.Hex() +
                                 ": covariance is not symmetric positive definite");
  }
  return core::Matrix6d(llt.solve(core::Matrix6d::Identity()));
}

}  // namespace

core::Expected<MapPoseGraph> BuildMapPoseGraph(const map::Map& map,
                                               const MapPoseGraphOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  MapPoseGraph built;
  built.graph.dimension = GraphDimension::k3d;
  std::unordered_map<map::VertexId, int64_t> graph_id;
  for (const map::MissionId& mission : map.mission_ids()) {
    for (const map::VertexId& v : map.MissionVertices(mission)) {
      const int64_t id = static_cast<int64_t>(built.vertex_ids.size());
      graph_id[v] = id;
      built.vertex_ids.push_back(v);
      PoseGraphVertex& vertex = built.graph.vertices[id];
      vertex.T_W_V = map.T_G_I(v);
      vertex.has_pose = true;
    }
  }

  core::Vector6d imu_sigmas;
  imu_sigmas << Eigen::Vector3d::Constant(options.imu_odometry_translation_sigma_m),
      Eigen::Vector3d::Constant(options.imu_odometry_rotation_sigma_rad);
  const core::Matrix6d imu_information = imu_sigmas.cwiseInverse().cwiseAbs2().asDiagonal();

  // Edges in vertex order, each once (at its from vertex): a deterministic graph for a given map.
  for (const map::VertexId& v : built.vertex_ids) {
    for (const map::EdgeId& edge_id : map.VertexEdges(v)) {
      const map::Edge& edge = map.edge(edge_id);
      if (edge.from != v) continue;
      PoseGraphEdge e;
      e.from = graph_id.at(edge.from);
      e.to = graph_id.at(edge.to);
      if (const auto* rel = std::get_if<map::RelativePoseEdge>(&edge.data)) {
        e.T_from_to = rel->T_A_B;
        LONGMAP_ASSIGN_OR_RETURN(e.information, Information(rel->covariance, edge_id));
      } else if (const auto* loop = std::get_if<map::LoopClosureEdge>(&edge.data)) {
        e.T_from_to = loop->T_A_B;
        LONGMAP_ASSIGN_OR_RETURN(e.information, Information(loop->covariance, edge_id));
        e.is_loop = true;
        e.switch_prior = 1.0;
        e.switch_value = loop->switch_variable;
        e.switch_variance = loop->switch_variance;
      } else {
        if (!options.odometry_from_imu_edges ||
            map.FindEdge(edge.from, edge.to, map::EdgeType::kRelativePose).valid()) {
          continue;
        }
        const core::SE3& T_M_A = map.vertex(edge.from).T_M_I;
        e.T_from_to = T_M_A.Inverse() * map.vertex(edge.to).T_M_I;
        e.information = imu_information;
        built.graph.edges.push_back(e);
        built.edge_ids.emplace_back();
        continue;
      }
      built.graph.edges.push_back(e);
      built.edge_ids.push_back(edge_id);
    }
  }
  return built;
}

core::Status ApplyPoseGraphToMap(const MapPoseGraph& built, map::Map* map) {
  if (built.graph.vertices.size() != built.vertex_ids.size() ||
      built.graph.edges.size() != built.edge_ids.size()) {
    return core::InvalidArgument("pose graph and its map id tables differ in size");
  }
  for (const map::VertexId& v : built.vertex_ids) {
    if (!map->HasVertex(v)) return core::NotFound("vertex " + v.Hex() + " is not in the map");
  }
  for (const map::EdgeId& e : built.edge_ids) {
    if (e.valid() && !map->HasEdge(e)) {
      return core::NotFound("edge " + e.Hex() + " is not in the map");
    }
  }
  for (size_t k = 0; k < built.graph.edges.size(); ++k) {
    const map::EdgeId& id = built.edge_ids[k];
    if (built.graph.edges[k].is_loop && map->edge(id).type() != map::EdgeType::kLoopClosure) {
      return core::InvalidArgument("edge " + id.Hex() + " is no longer a loop-closure edge");
    }
  }
  for (size_t k = 0; k < built.vertex_ids.size(); ++k) {
    map::Vertex& vertex = map->MutableVertex(built.vertex_ids[k]);
    const core::SE3& T_G_M = map->mission(vertex.mission_id).T_G_M;
    vertex.T_M_I = T_G_M.Inverse() * built.graph.Pose(static_cast<int64_t>(k));
  }
  for (size_t k = 0; k < built.graph.edges.size(); ++k) {
    if (!built.graph.edges[k].is_loop) continue;
    std::get<map::LoopClosureEdge>(map->MutableEdge(built.edge_ids[k]).data).switch_variable =
        built.graph.edges[k].switch_value;
  }
  return core::Status::Ok();
}

}  // namespace longmap::posegraph
