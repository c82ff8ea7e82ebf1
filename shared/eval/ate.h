#pragma once

// Absolute trajectory error (Sturm et al. 2012, the TUM RGB-D benchmark; evo's APE on the
// translation part): for associated ground-truth positions p_G_i and estimated positions already
// aligned into the ground-truth frame, e_i = |p_G_i - p_aligned_i| in metres; statistics over i.

#include <vector>

#include <Eigen/Core>

#include "shared/eval/error_statistics.h"

namespace longmap::eval {

struct AteResult {
  std::vector<double> errors_m;  // e_i, in pair order
  ErrorStatistics stats_m;
};

// p_G and p_aligned must have the same size (LONGMAP_CHECK).
AteResult ComputeAte(const std::vector<Eigen::Vector3d>& p_G,
                     const std::vector<Eigen::Vector3d>& p_aligned);

}  // namespace longmap::eval
