#pragma once

// The whole evaluation of an estimated trajectory against ground truth, as `longmap eval-traj`
// runs it: associate (association.h), align the estimate's positions onto the ground truth
// (alignment.h), ATE of the aligned positions (ate.h), optionally RPE of the aligned and, with
// Sim3, scaled estimate (rpe.h).

#include <optional>
#include <vector>

#include "shared/core/status.h"
#include "shared/eval/alignment.h"
#include "shared/eval/association.h"
#include "shared/eval/ate.h"
#include "shared/eval/rpe.h"
#include "shared/io/trajectory.h"

namespace longmap::eval {

enum class AssociationMethod {
  kAuto,  // by index when either trajectory was read from KITTI, else by timestamp
  kTimestamp,
  kIndex,
};

struct TrajectoryEvaluationOptions {
  AssociationMethod association = AssociationMethod::kAuto;
  TimestampAssociationOptions timestamp_association;
  AlignmentMethod alignment = AlignmentMethod::kSe3;
  std::optional<double> rpe_delta_m;  // RPE path delta in metres; no RPE when unset
  core::Status Validate() const;
};

struct TrajectoryEvaluation {
  AssociationMethod association = AssociationMethod::kTimestamp;  // the one used (never kAuto)
  size_t gt_poses = 0;
  size_t est_poses = 0;
  std::vector<AssociatedPair> pairs;
  Sim3Transform S_G_E;  // the alignment: p_G = S_G_E * p_E
  AteResult ate;
  std::optional<RpeResult> rpe;
};

// Fails on invalid options, when no pose associates, or when the alignment is degenerate.
core::Expected<TrajectoryEvaluation> EvaluateTrajectory(const io::Trajectory& gt,
                                                        const io::Trajectory& est,
                                                        const TrajectoryEvaluationOptions& options);

}  // namespace longmap::eval
