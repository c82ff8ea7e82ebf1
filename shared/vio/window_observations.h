#pragma once

// The window's reprojection terms as the window optimizer builds them, for everything that must
// see the same terms (the optimizer, the state covariance).

#include <cstdint>

#include "shared/core/check.h"
#include "shared/sensors/rig.h"
#include "shared/vio/reprojection_factor.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

// Calls visit(frame, camera, observation, residual) for every observation of `l` in a frame at or
// after its anchor (only frame `frame_id` when >= 0), the anchor camera's own excepted, that
// projects at the current estimate: Ceres needs a valid starting point, so a view that cannot
// project the point now is left out. The residual is the whitened one at the current estimate.
template <typename Visit>
inline void ForEachProjectingObservation(const sensors::Rig& rig, WindowState* state,
                                         const Landmark& l, int64_t frame_id, Visit&& visit) {
  WindowFrame* anchor = state->FindFrame(l.anchor_frame_id);
  LONGMAP_CHECK(anchor != nullptr, "landmark anchored outside the window");
  const core::SE3 T_M_Ia = anchor->State().T_M_I;
  for (auto& f : state->frames) {
    if (f->id < l.anchor_frame_id || (frame_id >= 0 && f->id != frame_id)) continue;
    const core::SE3 T_M_It = f->State().T_M_I;
    for (size_t c = 0; c < f->observations.size(); ++c) {
      if (f->id == l.anchor_frame_id && static_cast<int>(c) == l.anchor_camera) continue;
      const auto it = f->observations[c].find(l.track_id);
      if (it == f->observations[c].end()) continue;
      AnchoredObservation obs;
      obs.camera = &rig.cameras[c].camera;
      obs.T_I_Ca = rig.cameras[l.anchor_camera].T_I_C;
      obs.T_I_Ct = rig.cameras[c].T_I_C;
      obs.bearing_Ca = l.bearing_Ca;
      obs.uv_px = it->second.uv_px;
      obs.sigma_px = it->second.sigma_px;
      Eigen::Vector2d r;
      if (!AnchoredReprojectionResidual(obs, T_M_Ia, T_M_It, l.inverse_distance, &r)) continue;
      visit(f.get(), static_cast<int>(c), obs, r);
    }
  }
}

}  // namespace longmap::vio
