#include "mapper/join/join.h"

namespace longmap::join {
namespace {

template <typename Table>
core::Status CheckDisjoint(const Table& source, const Table& target, const char* what) {
  for (const auto& [id, entity] : source) {
    if (target.count(id) != 0) {
      return core::InvalidArgument(std::string(what) + " id " + id.Hex() + " is in both maps");
    }
  }
  return core::Status::Ok();
}

}  // namespace

core::Status JoinMaps(map::Map source, map::Map* target) {
  LONGMAP_RETURN_IF_ERROR(CheckDisjoint(source.missions(), target->missions(), "mission"));
  LONGMAP_RETURN_IF_ERROR(CheckDisjoint(source.vertices(), target->vertices(), "vertex"));
  LONGMAP_RETURN_IF_ERROR(CheckDisjoint(source.landmarks(), target->landmarks(), "landmark"));
  LONGMAP_RETURN_IF_ERROR(CheckDisjoint(source.edges(), target->edges(), "edge"));
  target->Reserve(target->num_vertices() + source.num_vertices(),
                  target->num_landmarks() + source.num_landmarks(),
                  target->num_edges() + source.num_edges());
  // Same order as a load: missions, landmarks, vertices (which bring their observations), edges.
  // The ids are disjoint and every Map is structurally valid (its own mutators saw to that), so
  // these succeed; an error here would be a bug, returned rather than aborting.
  for (const map::MissionId& id : source.mission_ids()) {
    LONGMAP_RETURN_IF_ERROR(target->AddMission(source.mission(id)));
  }
  for (const auto& [id, landmark] : source.landmarks()) {
    map::Landmark copy = landmark;
    copy.observations.clear();
    LONGMAP_RETURN_IF_ERROR(target->AddLandmark(std::move(copy)));
  }
  for (const map::MissionId& mission : source.mission_ids()) {
    for (const map::VertexId& id : source.MissionVertices(mission)) {
      LONGMAP_RETURN_IF_ERROR(target->AddVertex(std::move(source.MutableVertex(id))));
    }
  }
  for (const auto& [id, edge] : source.edges()) {
    LONGMAP_RETURN_IF_ERROR(target->AddEdge(edge));
  }
  return core::Status::Ok();
}

}  // namespace longmap::join
