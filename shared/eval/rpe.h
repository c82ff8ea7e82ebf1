#pragma once

// Relative pose error over a travelled distance (evo_rpe --delta D --delta_unit m, all_pairs off).
//
// Pair rule, evo's filters.filter_pairs_by_path exactly: walk the ground-truth poses i = 0..n-1
// accumulating the path length d += |p_G_i - p_G_(i-1)| (0 for i = 0); whenever d >= delta, mark
// pose i and restart d = 0 there. Consecutive marked poses (i, j) form the pairs. The first marked
// pose is the first one at which d reached delta, so, as in evo, the stretch from pose 0 to it is
// not a pair; every pair spans a ground-truth path of at least delta metres.
//
// Error of a pair, Sturm et al. 2012 / evo (translation and angle parts):
//   E_ij = (G_i^-1 G_j)^-1 (E_i^-1 E_j),   trans_i = |t(E_ij)| [m],   rot_i = angle(R(E_ij)) [deg]
// with G the ground-truth poses and E the estimated ones. E is invariant to a rigid alignment of
// the estimate but not to its scale: pass a Sim3-aligned estimate scaled (Sim3Transform::Apply).

#include <cstddef>
#include <vector>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/eval/error_statistics.h"

namespace longmap::eval {

struct PoseIndexPair {
  size_t i = 0;
  size_t j = 0;
};

struct RpeResult {
  std::vector<PoseIndexPair> pairs;
  std::vector<double> translation_errors_m;  // per pair
  std::vector<double> rotation_errors_deg;   // per pair
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;
};

// The pairs of the rule above; delta_m must be > 0 (LONGMAP_CHECK).
std::vector<PoseIndexPair> PairsByPathLength(const std::vector<core::SE3>& T_G_B, double delta_m);

// T_G_B (ground truth) and T_E_B (estimate) are associated pose by pose (same size, CHECK). Fails
// when delta_m <= 0 or when the ground truth is too short to give one pair.
core::Expected<RpeResult> ComputeRpe(const std::vector<core::SE3>& T_G_B,
                                     const std::vector<core::SE3>& T_E_B, double delta_m);

}  // namespace longmap::eval
