#pragma once

// Runs the estimator over a synthetic scene and scores it against the truth (tests, benchmark).

#include <vector>

#include "shared/vio/vio_estimator.h"
#include "tests/unit/vio/synthetic_vio_scene.h"

namespace longmap::vio::testing {

struct RunResult {
  std::vector<VioResult> results;      // one per frame
  std::vector<Eigen::Vector3d> p_est;  // tracking frames only
  std::vector<Eigen::Vector3d> p_true;
  std::vector<double> frame_ms;  // total per frame
  int first_tracking_frame = -1;
  int num_lost = 0;
};

RunResult RunEstimator(const Scene& scene, const VioEstimatorOptions& options,
                       const InitializerOptions& init = {});

struct TrajectoryScore {
  double ate_rmse_m = 0.0;
  double distance_m = 0.0;  // along the scored frames' truth
  double scale = 1.0;       // of the Sim3 alignment when with_scale
};
// ATE RMSE of frames [begin, end) of the tracked positions after an SE3 (or Sim3) alignment.
TrajectoryScore ScoreTrajectory(const std::vector<Eigen::Vector3d>& p_est,
                                const std::vector<Eigen::Vector3d>& p_true, bool with_scale);

}  // namespace longmap::vio::testing
