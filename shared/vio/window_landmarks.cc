#include "shared/vio/window_landmarks.h"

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
  if (max_landmarks <= 0) {
    return core::InvalidArgument("LandmarkOptions: max_landmarks must be > 0, got " +
                                 std::to_string(max_landmarks));
  }
  return core::Status::Ok();
}

namespace {

int NumInitialized(const WindowState& state) {
  int n = 0;
  for (const auto& [id, l] : state.landmarks) n += l.initialized ? 1 : 0;
  return n;
}

}  // namespace

int CreateLandmarks(const sensors::Rig& rig, const LandmarkOptions& options, WindowFrame* keyframe,
                    WindowState* state) {
  int created = 0;
  int initialized = NumInitialized(*state);
  const int num_cameras = static_cast<int>(rig.cameras.size());
  for (int c = 0; c < num_cameras; ++c) {
    for (const auto& [track, obs] : keyframe->observations[c]) {
      if (state->landmarks.count(track)) continue;
      Landmark l;
      l.track_id = track;
      l.anchor_frame_id = keyframe->id;
      l.anchor_camera = c;
      if (!rig.cameras[c].camera.Unproject(obs.uv_px, &l.bearing_Ca)) continue;
      if (initialized < options.max_landmarks) {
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
        l.initialized =
            TriangulateInverseDistance(l.bearing_Ca, views, options.stereo, &l.inverse_distance);
        initialized += l.initialized ? 1 : 0;
      }
      state->landmarks.emplace(track, l);
      ++created;
    }
  }
  return created;
}

int TriangulatePendingLandmarks(const sensors::Rig& rig, const LandmarkOptions& options,
                                WindowState* state) {
  int initialized = NumInitialized(*state);
  int count = 0;
  for (auto& [track, l] : state->landmarks) {
    if (l.initialized) continue;
    if (initialized >= options.max_landmarks) break;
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
      ++initialized;
      ++count;
    }
  }
  return count;
}

}  // namespace longmap::vio
