#include "shared/eval/map_alignment.h"

#include <vector>

namespace longmap::eval {

core::Expected<Sim3Transform> AlignMapToGroundTruth(const loc::LocalizationMap& map,
                                                    AlignmentMethod method) {
  std::vector<Eigen::Vector3d> p_G, p_W;
  for (const loc::LocalizationKeyframe& keyframe : map.keyframes()) {
    if (!keyframe.T_W_I_ground_truth) continue;
    p_G.push_back(keyframe.T_G_I.t());
    p_W.push_back(keyframe.T_W_I_ground_truth->t());
  }
  if (p_G.size() < 3) {
    return core::FailedPrecondition(
        "the map's ground-truth alignment needs 3 keyframes with ground truth, the map has " +
        std::to_string(p_G.size()) + " (of " + std::to_string(map.num_keyframes()) + ")");
  }
  return Align(p_G, p_W, method);
}

}  // namespace longmap::eval
