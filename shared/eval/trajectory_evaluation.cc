#include "shared/eval/trajectory_evaluation.h"

#include <cmath>
#include <cstdio>

namespace longmap::eval {
namespace {

std::string TimeRange(const io::Trajectory& trajectory) {
  char range[96];
  std::snprintf(range, sizeof(range), "%.3f s .. %.3f s",
                core::NsToSeconds(trajectory.poses.front().t_ns),
                core::NsToSeconds(trajectory.poses.back().t_ns));
  return range;
}

}  // namespace

core::Status TrajectoryEvaluationOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(timestamp_association.Validate());
  if (rpe_delta_m && !(*rpe_delta_m > 0.0 && std::isfinite(*rpe_delta_m))) {
    return core::InvalidArgument("rpe_delta_m must be a positive number of metres, got " +
                                 std::to_string(*rpe_delta_m));
  }
  return core::Status::Ok();
}

core::Expected<TrajectoryEvaluation> EvaluateTrajectory(
    const io::Trajectory& gt, const io::Trajectory& est,
    const TrajectoryEvaluationOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (gt.poses.empty() || est.poses.empty()) {
    return core::InvalidArgument(gt.poses.empty() ? "the ground truth has no poses"
                                                  : "the estimate has no poses");
  }
  TrajectoryEvaluation result;
  result.gt_poses = gt.poses.size();
  result.est_poses = est.poses.size();
  result.association = options.association;
  if (result.association == AssociationMethod::kAuto) {
    const bool kitti = gt.source_format == io::TrajectoryFormat::kKitti ||
                       est.source_format == io::TrajectoryFormat::kKitti;
    result.association = kitti ? AssociationMethod::kIndex : AssociationMethod::kTimestamp;
  }
  if (result.association == AssociationMethod::kIndex) {
    LONGMAP_ASSIGN_OR_RETURN(result.pairs, AssociateByIndex(gt, est));
  } else {
    result.pairs = AssociateByTimestamp(gt, est, options.timestamp_association);
    if (result.pairs.empty()) {
      char message[256];
      std::snprintf(message, sizeof(message),
                    "no estimated pose within %.3f ms of a ground-truth pose (ground truth %s, "
                    "estimate %s)",
                    core::NsToMilliseconds(options.timestamp_association.max_dt_ns),
                    TimeRange(gt).c_str(), TimeRange(est).c_str());
      return core::InvalidArgument(message);
    }
  }

  std::vector<Eigen::Vector3d> p_G, p_E;
  p_G.reserve(result.pairs.size());
  p_E.reserve(result.pairs.size());
  for (const AssociatedPair& pair : result.pairs) {
    p_G.push_back(gt.poses[pair.gt_index].T_W_B.t());
    p_E.push_back(est.poses[pair.est_index].T_W_B.t());
  }
  LONGMAP_ASSIGN_OR_RETURN(result.S_G_E, Align(p_E, p_G, options.alignment));

  std::vector<Eigen::Vector3d> p_aligned;
  p_aligned.reserve(p_E.size());
  for (const Eigen::Vector3d& p : p_E) p_aligned.push_back(result.S_G_E * p);
  result.ate = ComputeAte(p_G, p_aligned);

  if (options.rpe_delta_m) {
    std::vector<core::SE3> T_G_B, T_aligned;
    T_G_B.reserve(result.pairs.size());
    T_aligned.reserve(result.pairs.size());
    for (const AssociatedPair& pair : result.pairs) {
      T_G_B.push_back(gt.poses[pair.gt_index].T_W_B);
      T_aligned.push_back(result.S_G_E.Apply(est.poses[pair.est_index].T_W_B));
    }
    LONGMAP_ASSIGN_OR_RETURN(RpeResult rpe, ComputeRpe(T_G_B, T_aligned, *options.rpe_delta_m));
    result.rpe = std::move(rpe);
  }
  return result;
}

}  // namespace longmap::eval
