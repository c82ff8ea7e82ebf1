#include "shared/loc/absolute_pose_ransac.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/random.h"
#include "shared/loc/p3p.h"
#include "shared/loc/pose_refinement.h"

namespace longmap::loc {
namespace {

// Correspondences whose angular cost 1 - f.n is below `threshold`, best one per keypoint.
// Returns the number of inlier keypoints; fills *inliers when given.
int CollectInliers(const Eigen::Matrix3d& R_C_G, const Eigen::Vector3d& t_C_G,
                   std::span<const Eigen::Vector3d> bearings_C,
                   std::span<const Eigen::Vector3d> points_G, std::span<const uint32_t> keypoint_of,
                   double threshold, std::vector<uint32_t>* inliers) {
  if (inliers != nullptr) inliers->clear();
  int count = 0;
  uint32_t last_keypoint = std::numeric_limits<uint32_t>::max();
  double last_cost = 0.0;
  for (size_t i = 0; i < bearings_C.size(); ++i) {
    const Eigen::Vector3d p_C = R_C_G * points_G[i] + t_C_G;
    const double norm = p_C.norm();
    const double cost = 1.0 - bearings_C[i].dot(p_C) / norm;
    if (!(cost < threshold)) continue;
    const uint32_t keypoint = keypoint_of.empty() ? static_cast<uint32_t>(i) : keypoint_of[i];
    if (keypoint == last_keypoint && count > 0) {
      // Same keypoint again: keep the better of the two.
      if (inliers != nullptr && cost < last_cost) {
        inliers->back() = static_cast<uint32_t>(i);
        last_cost = cost;
      }
      continue;
    }
    ++count;
    last_keypoint = keypoint;
    last_cost = cost;
    if (inliers != nullptr) inliers->push_back(static_cast<uint32_t>(i));
  }
  return count;
}

}  // namespace

core::Status AbsolutePoseRansacOptions::Validate() const {
  if (!(pixel_sigma > 0.0) || !(focal_length_px > 0.0)) {
    return core::InvalidArgument("pose RANSAC: pixel_sigma and focal_length_px must be > 0");
  }
  if (max_iterations < 1) {
    return core::InvalidArgument("pose RANSAC: max_iterations must be >= 1, got " +
                                 std::to_string(max_iterations));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    return core::InvalidArgument("pose RANSAC: confidence must be in (0, 1)");
  }
  if (min_inliers < 3 || !(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0)) {
    return core::InvalidArgument("pose RANSAC: min_inliers must be >= 3 and min_inlier_ratio in [0, 1]");
  }
  return core::Status::Ok();
}

double AbsolutePoseRansacOptions::ThresholdAngleCost() const {
  return 1.0 - std::cos(std::atan(pixel_sigma / focal_length_px));
}

const char* PoseOutcomeName(PoseOutcome outcome) {
  switch (outcome) {
    case PoseOutcome::kAccepted: return "accepted";
    case PoseOutcome::kTooFewCorrespondences: return "too_few_correspondences";
    case PoseOutcome::kNoHypothesis: return "no_hypothesis";
    case PoseOutcome::kTooFewInliers: return "too_few_inliers";
    case PoseOutcome::kLowInlierRatio: return "low_inlier_ratio";
  }
  return "unknown";
}

AbsolutePoseResult EstimateAbsolutePose(std::span<const Eigen::Vector3d> bearings_C,
                                        std::span<const Eigen::Vector3d> points_G,
                                        std::span<const uint32_t> keypoint_of,
                                        const AbsolutePoseRansacOptions& options) {
  LONGMAP_CHECK(options.Validate().ok(), options.Validate().ToString());
  LONGMAP_CHECK(bearings_C.size() == points_G.size(), "bearings and points differ in count");
  LONGMAP_CHECK(keypoint_of.empty() || keypoint_of.size() == bearings_C.size(),
                "keypoint_of must be empty or one per correspondence");
  LONGMAP_CHECK(std::is_sorted(keypoint_of.begin(), keypoint_of.end()),
                "keypoint_of must be non-decreasing");
  AbsolutePoseResult result;
  const size_t n = bearings_C.size();
  result.num_keypoints = 0;
  for (size_t i = 0; i < n; ++i) {
    result.num_keypoints += keypoint_of.empty() || i == 0 || keypoint_of[i] != keypoint_of[i - 1];
  }
  if (result.num_keypoints < std::max(3, options.min_inliers)) return result;

  const double threshold = options.ThresholdAngleCost();
  const double log_failure = std::log(1.0 - options.confidence);
  core::Random random(options.seed);
  int best_count = 0;
  CameraPose best;
  int needed = options.max_iterations;
  int it = 0;
  for (; it < needed; ++it) {
    size_t s[3];
    bool distinct = false;
    for (int attempt = 0; attempt < 20 && !distinct; ++attempt) {
      for (size_t& v : s) v = random.UniformInt<size_t>(0, n - 1);
      auto key = [&](size_t i) { return keypoint_of.empty() ? i : size_t{keypoint_of[i]}; };
      distinct = key(s[0]) != key(s[1]) && key(s[0]) != key(s[2]) && key(s[1]) != key(s[2]);
    }
    if (!distinct) continue;
    const P3PSolutions solutions =
        SolveP3P({bearings_C[s[0]], bearings_C[s[1]], bearings_C[s[2]]},
                 {points_G[s[0]], points_G[s[1]], points_G[s[2]]});
    for (int k = 0; k < solutions.count; ++k) {
      const CameraPose& pose = solutions.poses[k];
      const int count = CollectInliers(pose.R_C_W, pose.t_C_W, bearings_C, points_G, keypoint_of,
                                       threshold, nullptr);
      if (count > best_count) {
        best_count = count;
        best = pose;
        const double w = static_cast<double>(count) / result.num_keypoints;
        const double p_good = w * w * w;
        if (p_good >= 1.0) {
          needed = it + 1;
        } else {
          const double n_needed = log_failure / std::log(1.0 - p_good);
          needed = static_cast<int>(std::min<double>(options.max_iterations, std::ceil(n_needed)));
        }
      }
    }
  }
  result.iterations = it;
  if (best_count == 0) {
    result.outcome = PoseOutcome::kNoHypothesis;
    return result;
  }
  result.T_G_C = core::SE3(best.R_C_W, best.t_C_W).Inverse();
  CollectInliers(best.R_C_W, best.t_C_W, bearings_C, points_G, keypoint_of, threshold, &result.inliers);

  if (options.refine && result.inliers.size() >= 3) {
    PoseRefinementOptions refine;
    refine.bearing_sigma_rad = std::atan(options.pixel_sigma / options.focal_length_px);
    // Refine, re-collect the inliers at the better pose, and again until they settle; the
    // reported covariance always belongs to the reported inlier set.
    for (int round = 0; round < 3; ++round) {
      const PoseRefinementResult refined =
          RefinePose(result.T_G_C, bearings_C, points_G, result.inliers, refine);
      result.T_G_C = refined.T_G_C;
      result.covariance = refined.covariance;
      result.covariance_valid = refined.covariance_valid;
      if (round == 2) break;
      const core::SE3 T_C_G = result.T_G_C.Inverse();
      std::vector<uint32_t> inliers;
      CollectInliers(T_C_G.R(), T_C_G.t(), bearings_C, points_G, keypoint_of, threshold, &inliers);
      if (inliers == result.inliers || inliers.size() < 3) break;
      result.inliers = std::move(inliers);
    }
  }
  const int num_inliers = static_cast<int>(result.inliers.size());
  result.inlier_ratio = static_cast<double>(num_inliers) / result.num_keypoints;
  if (num_inliers < options.min_inliers) {
    result.outcome = PoseOutcome::kTooFewInliers;
  } else if (result.inlier_ratio < options.min_inlier_ratio) {
    result.outcome = PoseOutcome::kLowInlierRatio;
  } else {
    result.outcome = PoseOutcome::kAccepted;
  }
  return result;
}

}  // namespace longmap::loc
