#pragma once

// The full consistency check of a map, for `longmap check`, for tests after every algorithm, and
// for the loader's caller. It returns the first inconsistency found, as a kCorrupt Status naming
// the entity (by id) and what is wrong:
//  - missions: valid rig, finite T_G_M and covariance;
//  - vertices: existing mission, one frame per rig camera, per-keypoint vectors of equal size,
//    finite pose / velocity / biases / keypoints, strictly increasing t_ns per mission;
//  - observations: every keypoint's landmark exists and links back to exactly that keypoint, every
//    backlink's keypoint exists and links forward to that landmark, no duplicate backlinks;
//  - landmarks: existing mission, finite position and covariance;
//  - edges: existing vertices; IMU and relative-pose edges join consecutive vertices of one mission
//    (from earlier); IMU samples finite, strictly increasing, inside [t_from, t_to]; covariances
//    finite; switch variable in [0, 1] with a positive variance.

#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::map {

core::Status CheckConsistency(const Map& map);

}  // namespace longmap::map
