#include "shared/vio/window_landmarks.h"

#include <cmath>
#include <string>

namespace longmap::vio {

core::Status LandmarkOptions::Validate() const {
  for (const auto* t : {&stereo, &motion}) {
    if (!(t->min_parallax_deg >= 0.0) || !(t->min_distance_m > 0.0) ||
        !(t->max_distance_m > t->min_distance_m) || !(t->max_ray_error_deg > 0.0)) {
      return core::InvalidArgument(
          "LandmarkOptions: triangulation limits must satisfy "
          "parallax >= 0, 0 < min_distance_m < max_distance_m, "
          "max_ray_error_deg > 0");
    }
  }
  if (max_landmarks <= 0 || max_window_landmarks < max_landmarks) {
    return core::InvalidArgument(
        "LandmarkOptions: expected 0 < max_landmarks <= max_window_landmarks, got " +
        std::to_string(max_landmarks) + " and " + std::to_string(max_window_landmarks));
  }
  return core::Status::Ok();
}

namespace {

bool Observes(const WindowFrame& frame, uint64_t track) {
  for (const auto& camera : frame.observations) {
    if (camera.count(track)) return true;
  }
  return false;
}

// What the budgets count: initialized landmarks that `newest` observes, and all of them.
struct LandmarkCount {
  int tracked = 0;
  int total = 0;

  bool Full(const LandmarkOptions& options) const {
    return tracked >= options.max_landmarks || total >= options.max_window_landmarks;
  }
};

LandmarkCount CountInitialized(const WindowState& state, const WindowFrame& newest) {
  LandmarkCount n;
  for (const auto& [track, l] : state.landmarks) {
    if (!l.initialized) continue;
    ++n.total;
    n.tracked += Observes(newest, track) ? 1 : 0;
  }
  return n;
}

}  // namespace

int CreateLandmarks(const sensors::Rig& rig, const LandmarkOptions& options, WindowFrame* keyframe,
                    WindowState* state) {
  int created = 0;
  LandmarkCount count = CountInitialized(*state, *keyframe);
  const int num_cameras = static_cast<int>(rig.cameras.size());
  for (int c = 0; c < num_cameras; ++c) {
    for (const auto& [track, obs] : keyframe->observations[c]) {
      if (state->landmarks.count(track)) continue;
      Landmark l;
      l.track_id = track;
      l.anchor_frame_id = keyframe->id;
      l.anchor_camera = c;
      if (!rig.cameras[c].camera.Unproject(obs.uv_px, &l.bearing_Ca)) continue;
      if (!count.Full(options)) {
        std::vector<TriangulationView> views;
        for (int o = 0; o < num_cameras; ++o) {
          if (o == c) continue;
          const auto it = keyframe->observations[o].find(track);
          if (it == keyframe->observations[o].end()) continue;
          TriangulationView v;
          v.T_Ck_Ca = rig.cameras[o].T_I_C.Inverse() * rig.cameras[c].T_I_C;
          if (!rig.cameras[o].camera.Unproject(it->second.uv_px, &v.bearing_Ck)) continue;
          views.push_back(v);
        }
        // A new landmark is observed in the keyframe by construction: it counts as tracked.
        l.initialized =
            TriangulateInverseDistance(l.bearing_Ca, views, options.stereo, &l.inverse_distance);
        count.tracked += l.initialized ? 1 : 0;
        count.total += l.initialized ? 1 : 0;
      }
      state->landmarks.emplace(track, l);
      ++created;
    }
  }
  return created;
}

int TriangulatePendingLandmarks(const sensors::Rig& rig, const LandmarkOptions& options,
                                WindowState* state) {
  if (state->frames.empty()) return 0;
  const WindowFrame& newest = *state->frames.back();
  LandmarkCount budget = CountInitialized(*state, newest);
  int count = 0;
  for (auto& [track, l] : state->landmarks) {
    if (l.initialized) continue;
    if (budget.Full(options)) break;
    const WindowFrame* anchor = state->FindFrame(l.anchor_frame_id);
    if (anchor == nullptr) continue;
    const core::SE3 T_M_Ca = anchor->State().T_M_I * rig.cameras[l.anchor_camera].T_I_C;
    std::vector<TriangulationView> views;
    for (const auto& f : state->frames) {
      if (f->id < l.anchor_frame_id) continue;
      const core::SE3 T_M_I = f->State().T_M_I;
      for (size_t c = 0; c < f->observations.size(); ++c) {
        if (f->id == l.anchor_frame_id && static_cast<int>(c) == l.anchor_camera) continue;
        const auto it = f->observations[c].find(track);
        if (it == f->observations[c].end()) continue;
        TriangulationView v;
        v.T_Ck_Ca = (T_M_I * rig.cameras[c].T_I_C).Inverse() * T_M_Ca;
        if (!rig.cameras[c].camera.Unproject(it->second.uv_px, &v.bearing_Ck)) continue;
        views.push_back(v);
      }
    }
    if (TriangulateInverseDistance(l.bearing_Ca, views, options.motion, &l.inverse_distance)) {
      l.initialized = true;
      budget.tracked += Observes(newest, track) ? 1 : 0;
      ++budget.total;
      ++count;
    }
  }
  return count;
}

int HandOverAnchors(const sensors::Rig& rig, WindowState* state) {
  if (state->frames.size() < 2) return 0;
  const WindowFrame& oldest = *state->frames.front();
  const WindowFrame& newest = *state->frames.back();
  const core::SE3 T_M_Io = oldest.State().T_M_I;
  int moved = 0;
  for (auto& [track, l] : state->landmarks) {
    if (l.anchor_frame_id != oldest.id || !Observes(newest, track)) continue;
    // The first later frame, and its first camera, that observes the track.
    const WindowFrame* anchor = nullptr;
    int camera = -1;
    const Observation* obs = nullptr;
    for (size_t k = 1; k < state->frames.size() && anchor == nullptr; ++k) {
      const WindowFrame& f = *state->frames[k];
      for (size_t c = 0; c < f.observations.size(); ++c) {
        const auto it = f.observations[c].find(track);
        if (it == f.observations[c].end()) continue;
        anchor = &f;
        camera = static_cast<int>(c);
        obs = &it->second;
        break;
      }
    }
    if (anchor == nullptr) continue;
    Eigen::Vector3d bearing;
    if (!rig.cameras[camera].camera.Unproject(obs->uv_px, &bearing)) continue;
    bearing.normalize();
    double rho = 0.0;
    if (l.initialized) {
      // p_Ca' = T_Ca'_M T_M_Ca (b / rho): the point the window holds, in the new anchor camera.
      const core::SE3 T_M_Ca = T_M_Io * rig.cameras[l.anchor_camera].T_I_C;
      const core::SE3 T_M_Cn = anchor->State().T_M_I * rig.cameras[camera].T_I_C;
      if (!(l.inverse_distance > 0.0)) continue;
      const Eigen::Vector3d p_Cn =
          T_M_Cn.Inverse() * (T_M_Ca * (l.bearing_Ca / l.inverse_distance));
      const double depth_m = bearing.dot(p_Cn);
      if (!(depth_m > 0.0) || !std::isfinite(depth_m)) continue;
      rho = 1.0 / depth_m;
    }
    l.anchor_frame_id = anchor->id;
    l.anchor_camera = camera;
    l.bearing_Ca = bearing;
    l.inverse_distance = rho;
    ++moved;
  }
  return moved;
}

}  // namespace longmap::vio
