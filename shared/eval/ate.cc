#include "shared/eval/ate.h"

#include "shared/core/check.h"

namespace longmap::eval {

AteResult ComputeAte(const std::vector<Eigen::Vector3d>& p_G,
                     const std::vector<Eigen::Vector3d>& p_aligned) {
  LONGMAP_CHECK(p_G.size() == p_aligned.size(), "ATE needs one estimate per ground-truth position");
  AteResult result;
  result.errors_m.reserve(p_G.size());
  for (size_t i = 0; i < p_G.size(); ++i) result.errors_m.push_back((p_G[i] - p_aligned[i]).norm());
  result.stats_m = ComputeErrorStatistics(result.errors_m);
  return result;
}

}  // namespace longmap::eval
