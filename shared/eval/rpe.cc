#include "shared/eval/rpe.h"

#include <cmath>
#include <cstdio>

#include "shared/core/so3.h"

namespace longmap::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

}  // namespace

std::vector<PoseIndexPair> PairsByPathLength(const std::vector<core::SE3>& T_G_B, double delta_m) {
  LONGMAP_CHECK(delta_m > 0.0, "the RPE path delta must be positive");
  std::vector<size_t> marked;
  double path_m = 0.0;
  for (size_t i = 0; i < T_G_B.size(); ++i) {
    if (i > 0) path_m += (T_G_B[i].t() - T_G_B[i - 1].t()).norm();
    if (path_m >= delta_m) {
      marked.push_back(i);
      path_m = 0.0;
    }
  }
  std::vector<PoseIndexPair> pairs;
  for (size_t k = 1; k < marked.size(); ++k) pairs.push_back({marked[k - 1], marked[k]});
  return pairs;
}

core::Expected<RpeResult> ComputeRpe(const std::vector<core::SE3>& T_G_B,
                                     const std::vector<core::SE3>& T_E_B, double delta_m) {
  LONGMAP_CHECK(T_G_B.size() == T_E_B.size(), "RPE needs one estimate per ground-truth pose");
  if (!(delta_m > 0.0) || !std::isfinite(delta_m)) {
    return core::InvalidArgument("RPE delta must be a positive number of metres, got " +
                                 std::to_string(delta_m));
  }
  RpeResult result;
  result.pairs = PairsByPathLength(T_G_B, delta_m);
  if (result.pairs.empty()) {
    double length_m = 0.0;
    for (size_t i = 1; i < T_G_B.size(); ++i) length_m += (T_G_B[i].t() - T_G_B[i - 1].t()).norm();
    char message[200];
    std::snprintf(message, sizeof(message),
                  "RPE delta %g m gives no pose pair: a pair needs two stretches of at least "
                  "delta on the ground-truth path, which is %g m long",
                  delta_m, length_m);
    return core::InvalidArgument(message);
  }
  for (const PoseIndexPair& pair : result.pairs) {
    const core::SE3 gt_relative = T_G_B[pair.i].Inverse() * T_G_B[pair.j];
    const core::SE3 est_relative = T_E_B[pair.i].Inverse() * T_E_B[pair.j];
    const core::SE3 error = gt_relative.Inverse() * est_relative;
    result.translation_errors_m.push_back(error.t().norm());
    result.rotation_errors_deg.push_back(core::LogSO3(error.q()).norm() * kRadToDeg);
  }
  result.translation_m = ComputeErrorStatistics(result.translation_errors_m);
  result.rotation_deg = ComputeErrorStatistics(result.rotation_errors_deg);
  return result;
}

}  // namespace longmap::eval
