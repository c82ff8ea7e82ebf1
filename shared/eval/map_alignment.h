#pragma once

// The ground-truth alignment of a localization map: T_W_G, from the map's frame G to the
// ground-truth world W, fitted once on the keyframes that carry ground truth (their estimated
// positions t(T_G_I) against the true t(T_W_I); alignment.h's `method`: se3, or yaw for a
// gravity-aligned map whose route is too straight to fix the roll about it). A pose T_G_B
// localized against the map is then scored as T_W_G * T_G_B with no further fit, so the map's
// own error stays in the score. `longmap localize` and `longmap eval-traj --locmap` use it; the
// daemon does not (it keeps no ground truth).

#include "shared/core/status.h"
#include "shared/eval/alignment.h"
#include "shared/loc/localization_map.h"

namespace longmap::eval {

// Fails when fewer than 3 keyframes have ground truth, or when their positions are degenerate
// for `method` (collinear for se3).
core::Expected<Sim3Transform> AlignMapToGroundTruth(const loc::LocalizationMap& map,
                                                    AlignmentMethod method);

}  // namespace longmap::eval
