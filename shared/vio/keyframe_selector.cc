#include "shared/vio/keyframe_selector.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace longmap::vio {

core::Status KeyframeOptions::Validate() const {
  if (!(min_parallax_px > 0.0) || !(min_shared_ratio >= 0.0 && min_shared_ratio <= 1.0) ||
      !(max_interval_s > 0.0) || !(min_interval_s >= 0.0 && min_interval_s < max_interval_s)) {
    return core::InvalidArgument(
        "KeyframeOptions: need min_parallax_px > 0, min_shared_ratio in [0, 1], "
        "0 <= min_interval_s < max_interval_s; got min_parallax_px=" +
        std::to_string(min_parallax_px) + " min_shared_ratio=" + std::to_string(min_shared_ratio) +
        " min_interval_s=" + std::to_string(min_interval_s) +
        " max_interval_s=" + std::to_string(max_interval_s));
  }
  return core::Status::Ok();
}

KeyframeDecision SelectKeyframe(const KeyframeOptions& options, const sensors::Camera& camera,
                                const core::SE3& T_I_C, const WindowFrame& keyframe,
                                const WindowFrame& frame) {
  KeyframeDecision d;
  const double dt_s = core::NsToSeconds(frame.t_ns - keyframe.t_ns);
  if (dt_s < options.min_interval_s) return d;
  const Eigen::Matrix3d R_C_Ckf =
      ((frame.State().T_M_I * T_I_C).q().conjugate() * (keyframe.State().T_M_I * T_I_C).q())
          .toRotationMatrix();
  const auto& kf_obs = keyframe.observations[0];
  const auto& obs = frame.observations[0];
  int shared = 0;
  double parallax_sum = 0.0;
  for (const auto& [track, o] : obs) {
    const auto it = kf_obs.find(track);
    if (it == kf_obs.end()) continue;
    Eigen::Vector3d b_kf, b;
    if (!camera.Unproject(it->second.uv_px, &b_kf) || !camera.Unproject(o.uv_px, &b)) continue;
    ++shared;
    parallax_sum += std::acos(std::clamp((R_C_Ckf * b_kf).dot(b), -1.0, 1.0));
  }
  d.shared_ratio = kf_obs.empty() ? 0.0 : static_cast<double>(shared) / kf_obs.size();
  d.mean_parallax_px = shared > 0 ? parallax_sum / shared * camera.MeanFocalLength() : 0.0;
  d.is_keyframe = dt_s >= options.max_interval_s || d.mean_parallax_px >= options.min_parallax_px ||
                  d.shared_ratio < options.min_shared_ratio;
  return d;
}

}  // namespace longmap::vio
