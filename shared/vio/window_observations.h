#pragma once

// The window's reprojection terms as the window optimizer builds them, for everything that must
// see the same terms (the optimizer, the state covariance): which observations, with which
// robust loss, from factors kept in pools.

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include <ceres/loss_function.h>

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

// Huber losses for whitened reprojection residuals, one per pixel sigma: the residual is
// whitened by sigma, so the threshold in its units is huber_px / sigma.
class WhitenedHuberLosses {
 public:
  explicit WhitenedHuberLosses(double huber_px) : huber_px_(huber_px) {}
  const ceres::LossFunction* For(double sigma_px) {
    std::unique_ptr<ceres::LossFunction>& loss = losses_[sigma_px];
    if (!loss) loss = std::make_unique<ceres::HuberLoss>(huber_px_ / sigma_px);
    return loss.get();
  }

 private:
  double huber_px_;
  std::map<double, std::unique_ptr<ceres::LossFunction>> losses_;
};

// Factors reused across builds: a keyframe solve has ~8000 visual terms, and allocating and
// freeing a factor for each on every solve was measurable malloc churn. Acquire(args) re-targets
// the next free factor (Factor::Reset(args)) or makes one (Factor(args)); ReleaseAll hands them
// all back, so factors of one build are valid until the next build starts (Ceres and the
// Marginalizer use them only during the call).
template <typename Factor>
class FactorPool {
 public:
  template <typename... Args>
  Factor* Acquire(const Args&... args) {
    if (used_ == factors_.size()) {
      factors_.push_back(std::make_unique<Factor>(args...));
    } else {
      factors_[used_]->Reset(args...);
    }
    return factors_[used_++].get();
  }
  void ReleaseAll() { used_ = 0; }

 private:
  std::vector<std::unique_ptr<Factor>> factors_;
  size_t used_ = 0;
};

}  // namespace longmap::vio
