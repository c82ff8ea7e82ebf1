#include "tests/unit/vio/vio_run.h"

#include <cmath>

#include "shared/core/check.h"
#include "shared/eval/alignment.h"

namespace longmap::vio::testing {

RunResult RunEstimator(const Scene& scene, const VioEstimatorOptions& options,
                       const InitializerOptions& init) {
  auto estimator = VioEstimator::Create(scene.rig, options, init);
  LONGMAP_CHECK(estimator.ok(), estimator.status().ToString());
  RunResult run;
  size_t next_imu = 0;
  for (size_t f = 0; f < scene.frames.size(); ++f) {
    const SceneFrame& frame = scene.frames[f];
    while (next_imu < scene.imu.size() && scene.imu[next_imu].t_ns <= frame.observations.t_ns) {
      LONGMAP_CHECK(estimator.value().AddImu(scene.imu[next_imu++]).ok(), "AddImu");
    }
    auto result = estimator.value().AddFrame(frame.observations);
    LONGMAP_CHECK(result.ok(), result.status().ToString());
    run.results.push_back(result.value());
    run.frame_ms.push_back(result.value().timing.total_ms);
    if (result.value().status == VioStatus::kLost) ++run.num_lost;
    if (result.value().status == VioStatus::kTracking) {
      if (run.first_tracking_frame < 0) run.first_tracking_frame = static_cast<int>(f);
      run.p_est.push_back(result.value().state.T_M_I.t());
      run.p_true.push_back(frame.truth.T_M_I.t());
    }
  }
  return run;
}

TrajectoryScore ScoreTrajectory(const std::vector<Eigen::Vector3d>& p_est,
                                const std::vector<Eigen::Vector3d>& p_true, bool with_scale) {
  TrajectoryScore score;
  LONGMAP_CHECK(p_est.size() == p_true.size() && p_est.size() >= 3, "ScoreTrajectory: sizes");
  auto S = eval::AlignUmeyama(p_est, p_true, with_scale);
  LONGMAP_CHECK(S.ok(), S.status().ToString());
  double sum = 0.0;
  for (size_t k = 0; k < p_est.size(); ++k) {
    sum += (S.value() * p_est[k] - p_true[k]).squaredNorm();
    if (k > 0) score.distance_m += (p_true[k] - p_true[k - 1]).norm();
  }
  score.ate_rmse_m = std::sqrt(sum / p_est.size());
  score.scale = S.value().scale;
  return score;
}

}  // namespace longmap::vio::testing
