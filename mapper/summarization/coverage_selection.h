#pragma once

// The selection problem under landmark summarization (Dymczyk et al. 2015, "The gist of maps -
// summarizing experience for lifelong localization" / "Keep it brief"): choose exactly N of the
// landmarks, maximizing their summed usefulness while every keyframe keeps seeing enough of them,
// as the integer linear program
//   max  sum_l s_l x_l - lambda sum_k zeta_k
//   s.t. sum_l x_l = N
//        sum_{l in L(k)} x_l + zeta_k >= r_k      for every keyframe k
//        x_l in {0, 1},  zeta_k >= 0
// with s_l the landmark's score (its observation count), L(k) the landmarks keyframe k sees and r_k
// its required count. The slack zeta_k makes the program feasible for any N and is penalized
// by lambda; with lambda > max_l s_l one missing landmark on any keyframe outweighs any score
// difference, so the program first minimizes the total coverage deficit, then maximizes the score.
// At an optimum zeta_k = max(0, r_k - coverage_k), so the objective of a selection x is
//   J(x) = sum_l s_l x_l - lambda sum_k max(0, r_k - sum_{l in L(k)} x_l).
//
// How we solve it at map scale (435k landmarks): a lazy greedy first (J is a modular term plus a
// truncated coverage term, monotone submodular in x, so greedy is within 1 - 1/e of the optimum
// and in practice far closer), then block-coordinate ascent with exact ILPs: the landmarks are cut
// into partitions of partition_size (maplab solves partitions of 5000 exactly), and each partition
// in turn is re-solved by CBC with everything outside it held fixed, its budget being the number
// of its landmarks the current selection keeps. The partition's ILP is exactly J restricted to it,
// and the current selection is fed to CBC as the incumbent, so no step can lower J; on a problem
// that fits one partition the result is the exact ILP optimum.

#include <cstdint>
#include <vector>

#include "shared/core/status.h"

namespace longmap::summarization {

struct CoverageProblem {
  std::vector<double> scores;                        // s_l >= 0, per landmark
  std::vector<std::vector<int>> keyframe_landmarks;  // L(k): distinct landmark indices
  std::vector<int> required;                         // r_k, per keyframe

  // Scores finite and >= 0, indices in range and distinct per keyframe, r_k >= 0.
  core::Status Validate() const;
};

struct CoverageSelectionOptions {
  int partition_size = 5000;           // landmarks per exact ILP (maplab's partition size)
  double seconds_per_partition = 2.0;  // CBC's time limit per partition; the incumbent stays
  // Wall-clock budget of all partitions together (the greedy result is always complete): each
  // partition gets min(seconds_per_partition, what is left / partitions left).
  double max_seconds = 60.0;
  bool exact = true;  // false: the greedy selection only

  core::Status Validate() const;
};

struct CoverageSelection {
  std::vector<char> selected;  // x_l, per landmark
  double greedy_objective = 0.0;
  double objective = 0.0;  // J of `selected`
  int partitions = 0;
  int partitions_proven_optimal = 0;
};

// J(x) for lambda = slack_weight.
double CoverageObjective(const CoverageProblem& problem, const std::vector<char>& selected,
                         double slack_weight);

// Selects exactly min(keep, number of landmarks) landmarks. slack_weight is lambda (> 0).
core::Expected<CoverageSelection> SelectLandmarks(const CoverageProblem& problem, int64_t keep,
                                                  double slack_weight,
                                                  const CoverageSelectionOptions& options);

}  // namespace longmap::summarization
