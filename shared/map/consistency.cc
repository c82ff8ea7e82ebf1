#include "shared/map/consistency.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace longmap::map {
namespace {

bool Finite(const core::SE3& T) {
  return T.q().coeffs().allFinite() && T.t().allFinite();
}

core::Status Bad(const std::string& message) { return core::Corrupt(message); }

core::Status CheckMission(const Mission& m) {
  const std::string what = "mission " + m.id.Hex();
  const core::Status rig = m.rig.Validate();
  if (!rig.ok()) return Bad(what + ": rig: " + rig.message());
  if (!Finite(m.T_G_M)) return Bad(what + ": T_G_M is not finite");
  if (!m.T_G_M_covariance.allFinite()) return Bad(what + ": T_G_M covariance is not finite");
  return core::Status::Ok();
}

core::Status CheckVertex(const Map& map, const Vertex& v) {
  const std::string what = "vertex " + v.id.Hex();
  if (!map.HasMission(v.mission_id)) return Bad(what + ": no mission " + v.mission_id.Hex());
  const Mission& m = map.mission(v.mission_id);
  if (v.frames.size() != m.rig.cameras.size()) {
    return Bad(what + ": " + std::to_string(v.frames.size()) + " frames for " +
               std::to_string(m.rig.cameras.size()) + " cameras");
  }
  if (!Finite(v.T_M_I) || !v.v_M.allFinite() || !v.accel_bias.allFinite() ||
      !v.gyro_bias.allFinite()) {
    return Bad(what + ": pose, velocity or bias is not finite");
  }
  if (v.T_W_I_ground_truth && !Finite(*v.T_W_I_ground_truth)) {
    return Bad(what + ": ground-truth pose is not finite");
  }
  for (size_t c = 0; c < v.frames.size(); ++c) {
    const VisualFrame& f = v.frames[c];
    const std::string frame = what + " camera " + std::to_string(c);
    if (f.descriptors.size() != f.size() * kDescriptorBytes || f.track_ids.size() != f.size() ||
        f.landmark_ids.size() != f.size()) {
      return Bad(frame + ": keypoint, descriptor, track and landmark counts disagree");
    }
    for (size_t k = 0; k < f.size(); ++k) {
      const Keypoint& kp = f.keypoints[k];
      const std::string keypoint = frame + " keypoint " + std::to_string(k);
      if (!kp.uv_px.allFinite() || !std::isfinite(kp.scale_px) ||
          !std::isfinite(kp.orientation_rad) || !std::isfinite(kp.uncertainty_px) ||
          !(kp.uncertainty_px > 0.0)) {
        return Bad(keypoint + ": non-finite values or a non-positive uncertainty");
      }
      const LandmarkId& l = f.landmark_ids[k];
      if (!l.valid()) continue;
      if (!map.HasLandmark(l)) return Bad(keypoint + ": observes missing landmark " + l.Hex());
      const Observation o{v.id, static_cast<int>(c), static_cast<int>(k)};
      const auto& backlinks = map.landmark(l).observations;
      if (std::find(backlinks.begin(), backlinks.end(), o) == backlinks.end()) {
        return Bad(keypoint + ": observes landmark " + l.Hex() + ", which has no backlink to it");
      }
    }
  }
  return core::Status::Ok();
}

core::Status CheckLandmark(const Map& map, const Landmark& l, size_t* num_backlinks) {
  const std::string what = "landmark " + l.id.Hex();
  if (!map.HasMission(l.mission_id)) return Bad(what + ": no mission " + l.mission_id.Hex());
  if (!l.p_M.allFinite()) return Bad(what + ": position is not finite");
  if (l.covariance_M && !l.covariance_M->allFinite()) return Bad(what + ": covariance is not finite");
  for (const Observation& o : l.observations) {
    const std::string backlink = what + ": backlink to vertex " + o.vertex_id.Hex() + " camera " +
                                 std::to_string(o.camera_index) + " keypoint " +
                                 std::to_string(o.keypoint_index);
    if (!map.HasVertex(o.vertex_id)) return Bad(backlink + ": no such vertex");
    const Vertex& v = map.vertex(o.vertex_id);
    if (o.camera_index < 0 || o.camera_index >= static_cast<int>(v.frames.size()) ||
        o.keypoint_index < 0 ||
        o.keypoint_index >= static_cast<int>(v.frames[o.camera_index].landmark_ids.size())) {
      return Bad(backlink + ": no such keypoint");
    }
    const LandmarkId& forward = v.frames[o.camera_index].landmark_ids[o.keypoint_index];
    if (forward != l.id) {
      return Bad(backlink + ": the keypoint observes " +
                 (forward.valid() ? "landmark " + forward.Hex() : std::string("no landmark")));
    }
  }
  *num_backlinks += l.observations.size();
  return core::Status::Ok();
}

core::Status CheckEdge(const Map& map, const Edge& e) {
  const std::string what = std::string(EdgeTypeName(e.type())) + " edge " + e.id.Hex();
  if (!map.HasVertex(e.from)) return Bad(what + ": no from vertex " + e.from.Hex());
  if (!map.HasVertex(e.to)) return Bad(what + ": no to vertex " + e.to.Hex());
  if (e.type() == EdgeType::kImu || e.type() == EdgeType::kRelativePose) {
    if (map.NextVertex(e.from) != e.to) {
      return Bad(what + ": vertices " + e.from.Hex() + " -> " + e.to.Hex() +
                 " are not consecutive vertices of one mission");
    }
  }
  if (const auto* imu = std::get_if<ImuEdge>(&e.data)) {
    const core::TimeNs t_from = map.vertex(e.from).t_ns;
    const core::TimeNs t_to = map.vertex(e.to).t_ns;
    for (size_t i = 0; i < imu->samples.size(); ++i) {
      const sensors::ImuSample& s = imu->samples[i];
      const std::string sample = what + ": sample " + std::to_string(i);
      if (!s.accel_mps2.allFinite() || !s.gyro_radps.allFinite()) return Bad(sample + ": not finite");
      if (s.t_ns < t_from || s.t_ns > t_to) {
        return Bad(sample + ": t_ns " + std::to_string(s.t_ns) + " outside [" +
                   std::to_string(t_from) + ", " + std::to_string(t_to) + "]");
      }
      if (i > 0 && s.t_ns <= imu->samples[i - 1].t_ns) {
        return Bad(sample + ": timestamps not strictly increasing");
      }
    }
  } else if (const auto* rel = std::get_if<RelativePoseEdge>(&e.data)) {
    if (!Finite(rel->T_A_B) || !rel->covariance.allFinite()) return Bad(what + ": not finite");
  } else if (const auto* lc = std::get_if<LoopClosureEdge>(&e.data)) {
    if (!Finite(lc->T_A_B) || !lc->covariance.allFinite()) return Bad(what + ": not finite");
    if (!(lc->switch_variable >= 0.0 && lc->switch_variable <= 1.0)) {
      return Bad(what + ": switch variable " + std::to_string(lc->switch_variable) +
                 " outside [0, 1]");
    }
    if (!(lc->switch_variance > 0.0) || !std::isfinite(lc->switch_variance)) {
      return Bad(what + ": switch variance must be positive and finite");
    }
  }
  return core::Status::Ok();
}

}  // namespace

core::Status CheckConsistency(const Map& map) {
  for (const MissionId& id : map.mission_ids()) {
    LONGMAP_RETURN_IF_ERROR(CheckMission(map.mission(id)));
    const std::vector<VertexId>& order = map.MissionVertices(id);
    for (size_t i = 0; i < order.size(); ++i) {
      const Vertex& v = map.vertex(order[i]);
      if (v.mission_id != id) {
        return Bad("vertex " + v.id.Hex() + " is listed under mission " + id.Hex() +
                   " but belongs to mission " + v.mission_id.Hex());
      }
      if (i > 0 && v.t_ns <= map.vertex(order[i - 1]).t_ns) {
        return Bad("vertex " + v.id.Hex() + ": t_ns not after the previous vertex of its mission");
      }
    }
  }
  size_t num_forward = 0;
  for (const auto& [id, v] : map.vertices()) {
    LONGMAP_RETURN_IF_ERROR(CheckVertex(map, v));
    for (const VisualFrame& f : v.frames) {
      for (const LandmarkId& l : f.landmark_ids) num_forward += l.valid() ? 1 : 0;
    }
  }
  size_t num_backlinks = 0;
  for (const auto& [id, l] : map.landmarks()) {
    LONGMAP_RETURN_IF_ERROR(CheckLandmark(map, l, &num_backlinks));
  }
  // Every forward link has a backlink and every backlink a forward link; equal counts then rule
  // out a duplicated backlink.
  if (num_forward != num_backlinks) {
    return Bad(std::to_string(num_backlinks) + " landmark backlinks for " +
               std::to_string(num_forward) + " keypoint links: a backlink is duplicated");
  }
  for (const auto& [id, e] : map.edges()) LONGMAP_RETURN_IF_ERROR(CheckEdge(map, e));
  return core::Status::Ok();
}

}  // namespace longmap::map
