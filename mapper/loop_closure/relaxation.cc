#include "mapper/loop_closure/relaxation.h"

#include <algorithm>
#include <unordered_map>
#include <vector>

#include "shared/core/log.h"

namespace longmap::loop_closure {

core::Status RelaxationOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(detection.Validate());
  LONGMAP_RETURN_IF_ERROR(graph.Validate());
  return optimizer.Validate();
}

int64_t MoveLandmarksWithVertices(const std::unordered_map<map::VertexId, core::SE3>& T_M_I_before,
                                  map::Map* map) {
  int64_t moved = 0;
  for (const auto& [id, landmark] : map->landmarks()) {
    // The earliest observer of the landmark's own mission.
    const map::Vertex* first = nullptr;
    for (const map::Observation& o : landmark.observations) {
      const map::Vertex& v = map->vertex(o.vertex_id);
      if (v.mission_id != landmark.mission_id) continue;
      if (first == nullptr || v.t_ns < first->t_ns) first = &v;
    }
    if (first == nullptr) continue;
    const auto before = T_M_I_before.find(first->id);
    if (before == T_M_I_before.end()) continue;
    const core::SE3 correction = first->T_M_I * before->second.Inverse();
    map->MutableLandmark(id).p_M = correction * landmark.p_M;
    ++moved;
  }
  return moved;
}

core::Expected<RelaxationReport> RelaxMap(map::Map* map, const RelaxationOptions& options,
                                          map::IdGenerator* ids,
                                          const loc::DescriptorProjection* projection,
                                          core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  RelaxationReport report;
  LONGMAP_ASSIGN_OR_RETURN(report.detection,
                           DetectLoopClosures(*map, options.detection, projection, progress));

  // Only the edges change before the solve has succeeded; on a failure they are removed again,
  // so the map is left as it was (and never copied: maps are large).
  LONGMAP_ASSIGN_OR_RETURN(const std::vector<map::EdgeId> added,
                           AddLoopClosureEdges(report.detection, options.detection, ids, map));
  report.loop_edges_added = static_cast<int>(added.size());
  auto undo = [&](const core::Status& status) {
    for (const map::EdgeId& e : added) LONGMAP_CHECK(map->RemoveEdge(e).ok(), "removing an edge just added");
    return status;
  };
  auto built = posegraph::BuildMapPoseGraph(*map, options.graph);
  if (!built.ok()) return undo(built.status());
  report.loop_edges_total = static_cast<int>(built->graph.NumLoopEdges());
  if (report.loop_edges_total > 0) {
    auto solve = posegraph::OptimizePoseGraph(options.optimizer, &built->graph);
    if (!solve.ok()) return undo(solve.status());
    report.solve = *solve;
    std::unordered_map<map::VertexId, core::SE3> T_M_I_before;
    std::unordered_map<map::VertexId, Eigen::Vector3d> p_G_before;
    for (const auto& [id, vertex] : map->vertices()) {
      T_M_I_before.emplace(id, vertex.T_M_I);
      p_G_before.emplace(id, map->T_G_I(id).t());
    }
    if (const core::Status applied = posegraph::ApplyPoseGraphToMap(*built, map); !applied.ok()) {
      return undo(applied);
    }
    report.optimized = true;
    for (const auto& [id, p_G] : p_G_before) {
      report.max_vertex_correction_m =
          std::max(report.max_vertex_correction_m, (map->T_G_I(id).t() - p_G).norm());
    }
    report.landmarks_moved = MoveLandmarksWithVertices(T_M_I_before, map);
    LONGMAP_LOG_INFO("relax: {} loop edges ({} switched off), cost {:.4g} -> {:.4g} in {} iterations, "
                     "largest vertex correction {:.3f} m",
                     report.loop_edges_total, report.solve.loops_switched_off, report.solve.initial_cost,
                     report.solve.final_cost, report.solve.iterations, report.max_vertex_correction_m);
  } else {
    LONGMAP_LOG_INFO("relax: no loop closure found, poses unchanged");
  }
  if (!options.keep_loop_closure_edges) {
    std::vector<map::EdgeId> loops;
    for (const auto& [id, edge] : map->edges()) {
      if (edge.type() == map::EdgeType::kLoopClosure) loops.push_back(id);
    }
    for (const map::EdgeId& id : loops) LONGMAP_CHECK(map->RemoveEdge(id).ok(), "removing a loop edge");
  }
  return report;
}

}  // namespace longmap::loop_closure
