#include "mapper/summarization/coverage_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <utility>

#include <coin/CbcModel.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <coin/OsiClpSolverInterface.hpp>

#include "shared/core/time.h"

namespace longmap::summarization {
namespace {

// K(l): the keyframes that see landmark l (the transpose of keyframe_landmarks).
std::vector<std::vector<int>> LandmarkKeyframes(const CoverageProblem& p) {
  std::vector<std::vector<int>> result(p.scores.size());
  for (size_t k = 0; k < p.keyframe_landmarks.size(); ++k) {
    for (const int l : p.keyframe_landmarks[k]) result[l].push_back(static_cast<int>(k));
  }
  return result;
}

// Lazy greedy: the marginal gain of l is s_l + lambda * |{k in K(l) : coverage_k < r_k}|, which
// only shrinks as the selection grows, so a popped entry whose recomputed gain still tops the
// heap is the true best (Minoux's accelerated greedy). Ties go to the lower index.
std::vector<char> Greedy(const CoverageProblem& p,
                         const std::vector<std::vector<int>>& keyframes_of, int64_t keep,
                         double lambda, std::vector<int>* coverage) {
  const size_t n = p.scores.size();
  std::vector<char> selected(n, 0);
  coverage->assign(p.required.size(), 0);
  auto gain = [&](int l) {
    double g = p.scores[l];
    for (const int k : keyframes_of[l]) g += (*coverage)[k] < p.required[k] ? lambda : 0.0;
    return g;
  };
  std::priority_queue<std::pair<double, int>> heap;  // (gain, -index)
  for (size_t l = 0; l < n; ++l) heap.emplace(gain(static_cast<int>(l)), -static_cast<int>(l));
  for (int64_t chosen = 0; chosen < keep && !heap.empty();) {
    const int l = -heap.top().second;
    heap.pop();
    const double g = gain(l);
    if (!heap.empty() && std::make_pair(g, -l) < heap.top()) {
      heap.emplace(g, -l);
      continue;
    }
    selected[l] = 1;
    for (const int k : keyframes_of[l]) ++(*coverage)[k];
    ++chosen;
  }
  return selected;
}

struct PartitionResult {
  bool improved = false;
  bool proven_optimal = false;
};

// Re-solves the landmarks of one partition exactly with everything else fixed (see the header).
// `coverage` holds sum_{l in L(k)} x_l for the whole selection and is kept in step.
PartitionResult SolvePartition(const CoverageProblem& p,
                               const std::vector<std::vector<int>>& keyframes_of,
                               const std::vector<int>& partition, double lambda, double seconds,
                               std::vector<char>* selected, std::vector<int>* coverage,
                               std::vector<int>* column_of, std::vector<int>* row_stamp) {
  PartitionResult result;
  const int n = static_cast<int>(partition.size());
  int budget = 0;
  for (int j = 0; j < n; ++j) {
    (*column_of)[partition[j]] = j;
    budget += (*selected)[partition[j]];
  }
  auto cleanup = [&]() {
    for (const int l : partition) (*column_of)[l] = -1;
  };
  if (budget == 0 || budget == n) {  // nothing to choose
    cleanup();
    result.proven_optimal = true;
    return result;
  }
  // Rows: the budget, then one per keyframe of the partition still short of its requirement once
  // the landmarks outside the partition are counted.
  std::vector<int> rows_k;
  std::vector<int> row_need;
  std::vector<int> row_inside_selected;
  std::vector<int> triplet_rows, triplet_cols;
  std::vector<double> triplet_values;
  for (int j = 0; j < n; ++j) {
    triplet_rows.push_back(0);
    triplet_cols.push_back(j);
    triplet_values.push_back(1.0);
  }
  for (int j = 0; j < n; ++j) {
    for (const int k : keyframes_of[partition[j]]) {
      if ((*row_stamp)[k] == partition[0]) continue;  // already considered for this partition
      (*row_stamp)[k] = partition[0];
      int inside = 0, inside_selected = 0;
      for (const int l : p.keyframe_landmarks[k]) {
        if ((*column_of)[l] < 0) continue;
        ++inside;
        inside_selected += (*selected)[l];
      }
      const int need = p.required[k] - ((*coverage)[k] - inside_selected);
      if (need <= 0 || inside == 0) continue;
      const int row = static_cast<int>(rows_k.size()) + 1;
      for (const int l : p.keyframe_landmarks[k]) {
        if ((*column_of)[l] < 0) continue;
        triplet_rows.push_back(row);
        triplet_cols.push_back((*column_of)[l]);
        triplet_values.push_back(1.0);
      }
      triplet_rows.push_back(row);
      triplet_cols.push_back(n + static_cast<int>(rows_k.size()));  // the slack zeta_k
      triplet_values.push_back(1.0);
      rows_k.push_back(k);
      row_need.push_back(need);
      row_inside_selected.push_back(inside_selected);
    }
  }
  const int m = static_cast<int>(rows_k.size());
  const int columns = n + m;
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> col_lb(columns, 0.0), col_ub(columns, 1.0), objective(columns, 0.0);
  std::vector<double> row_lb(m + 1), row_ub(m + 1, infinity);
  row_lb[0] = row_ub[0] = budget;
  std::vector<double> incumbent(columns, 0.0);  // x, then zeta = max(0, need - inside)
  double incumbent_cost = 0.0;                  // CBC minimizes: -sum s x + lambda sum zeta
  for (int j = 0; j < n; ++j) {
    objective[j] = -p.scores[partition[j]];
    incumbent[j] = (*selected)[partition[j]];
    incumbent_cost += objective[j] * incumbent[j];
  }
  for (int i = 0; i < m; ++i) {
    col_ub[n + i] = row_need[i];
    objective[n + i] = lambda;
    row_lb[i + 1] = row_need[i];
    incumbent[n + i] = std::max(0, row_need[i] - row_inside_selected[i]);
    incumbent_cost += lambda * incumbent[n + i];
  }
  const CoinPackedMatrix matrix(false, triplet_rows.data(), triplet_cols.data(),
                                triplet_values.data(),
                                static_cast<CoinBigIndex>(triplet_values.size()));
  OsiClpSolverInterface solver;
  solver.messageHandler()->setLogLevel(0);
  solver.loadProblem(matrix, col_lb.data(), col_ub.data(), objective.data(), row_lb.data(),
                     row_ub.data());
  for (int j = 0; j < n; ++j) solver.setInteger(j);
  CbcModel model(solver);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  model.solver()->messageHandler()->setLogLevel(0);
  model.setMaximumSeconds(seconds);
  // The current selection is the incumbent: a cutoff just below its cost makes CBC search only
  // for strictly better selections. Finding none (proven infeasible under the cutoff) proves the
  // incumbent optimal; running out of time keeps it.
  model.setCutoff(incumbent_cost - 1e-7 * (1.0 + std::abs(incumbent_cost)));
  model.branchAndBound();
  result.proven_optimal =
      !model.isSecondsLimitReached() && (model.isProvenOptimal() || model.isProvenInfeasible());
  const double* best = model.bestSolution();
  if (best != nullptr && model.getObjValue() < incumbent_cost - 1e-9) {
    std::vector<char> candidate(n);
    int count = 0;
    for (int j = 0; j < n; ++j) count += (candidate[j] = best[j] > 0.5 ? 1 : 0);
    if (count == budget) {  // CBC's integrality tolerance aside, it always is
      for (int j = 0; j < n; ++j) {
        const int l = partition[j];
        if (candidate[j] == (*selected)[l]) continue;
        const int delta = candidate[j] ? 1 : -1;
        for (const int k : keyframes_of[l]) (*coverage)[k] += delta;
        (*selected)[l] = candidate[j];
      }
      result.improved = true;
    }
  }
  cleanup();
  return result;
}

}  // namespace

core::Status CoverageProblem::Validate() const {
  if (required.size() != keyframe_landmarks.size()) {
    return core::InvalidArgument("coverage problem: " + std::to_string(required.size()) +
                                 " requirements for " + std::to_string(keyframe_landmarks.size()) +
                                 " keyframes");
  }
  for (size_t l = 0; l < scores.size(); ++l) {
    if (!(scores[l] >= 0.0) || !std::isfinite(scores[l])) {
      return core::InvalidArgument("coverage problem: landmark " + std::to_string(l) + " score " +
                                   std::to_string(scores[l]) + " is not finite and >= 0");
    }
  }
  std::vector<size_t> seen(scores.size(), std::numeric_limits<size_t>::max());
  for (size_t k = 0; k < keyframe_landmarks.size(); ++k) {
    if (required[k] < 0) {
      return core::InvalidArgument("coverage problem: keyframe " + std::to_string(k) +
                                   " requires " + std::to_string(required[k]));
    }
    for (const int l : keyframe_landmarks[k]) {
      if (l < 0 || static_cast<size_t>(l) >= scores.size() || seen[l] == k) {
        return core::InvalidArgument("coverage problem: keyframe " + std::to_string(k) +
                                     ": landmark index " + std::to_string(l) +
                                     " out of range or repeated");
      }
      seen[l] = k;
    }
  }
  return core::Status::Ok();
}

core::Status CoverageSelectionOptions::Validate() const {
  if (partition_size < 2) {
    return core::InvalidArgument("summarize option partition_size: expected >= 2, got " +
                                 std::to_string(partition_size));
  }
  if (!(max_seconds > 0.0)) {
    return core::InvalidArgument("summarize option max_seconds: expected > 0, got " +
                                 std::to_string(max_seconds));
  }
  if (!(seconds_per_partition > 0.0)) {
    return core::InvalidArgument("summarize option seconds_per_partition: expected > 0, got " +
                                 std::to_string(seconds_per_partition));
  }
  return core::Status::Ok();
}

double CoverageObjective(const CoverageProblem& problem, const std::vector<char>& selected,
                         double slack_weight) {
  LONGMAP_CHECK(selected.size() == problem.scores.size(), "selection size");
  double score = 0.0, deficit = 0.0;
  for (size_t l = 0; l < selected.size(); ++l) score += selected[l] ? problem.scores[l] : 0.0;
  for (size_t k = 0; k < problem.keyframe_landmarks.size(); ++k) {
    int covered = 0;
    for (const int l : problem.keyframe_landmarks[k]) covered += selected[l];
    deficit += std::max(0, problem.required[k] - covered);
  }
  return score - slack_weight * deficit;
}

core::Expected<CoverageSelection> SelectLandmarks(const CoverageProblem& problem, int64_t keep,
                                                  double slack_weight,
                                                  const CoverageSelectionOptions& options) {
  LONGMAP_RETURN_IF_ERROR(problem.Validate());
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (keep < 0)
    return core::InvalidArgument("summarize: keep must be >= 0, got " + std::to_string(keep));
  if (!(slack_weight > 0.0) || !std::isfinite(slack_weight)) {
    return core::InvalidArgument("summarize: slack weight must be > 0, got " +
                                 std::to_string(slack_weight));
  }
  const std::vector<std::vector<int>> keyframes_of = LandmarkKeyframes(problem);
  const size_t n = problem.scores.size();
  CoverageSelection result;
  std::vector<int> coverage;
  result.selected = Greedy(problem, keyframes_of, std::min<int64_t>(keep, static_cast<int64_t>(n)),
                           slack_weight, &coverage);
  result.greedy_objective = CoverageObjective(problem, result.selected, slack_weight);
  if (options.exact && keep > 0 && static_cast<size_t>(keep) < n) {
    // Partitions of landmarks that keyframes see together: ordered by their first keyframe
    // (keyframes come in mission and time order), so most of a keyframe's landmarks share one.
    std::vector<int> first_keyframe(n, std::numeric_limits<int>::max());
    for (size_t l = 0; l < n; ++l) {
      for (const int k : keyframes_of[l]) first_keyframe[l] = std::min(first_keyframe[l], k);
    }
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return first_keyframe[a] < first_keyframe[b]; });
    std::vector<int> column_of(n, -1), row_stamp(problem.required.size(), -1);
    const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
    const size_t num_partitions = (n + options.partition_size - 1) / options.partition_size;
    for (size_t begin = 0; begin < n; begin += options.partition_size) {
      const double spent_s = core::NsToSeconds(core::MonotonicClock::Instance().NowNs() - start_ns);
      const double left = static_cast<double>(num_partitions - begin / options.partition_size);
      const double seconds = std::min(options.seconds_per_partition,
                                      std::max(0.0, options.max_seconds - spent_s) / left);
      if (seconds <= 0.0) break;  // budget spent: the rest keep the greedy selection
      const std::vector<int> partition(
          order.begin() + static_cast<std::ptrdiff_t>(begin),
          order.begin() + static_cast<std::ptrdiff_t>(std::min(n, begin + options.partition_size)));
      const PartitionResult r =
          SolvePartition(problem, keyframes_of, partition, slack_weight, seconds, &result.selected,
                         &coverage, &column_of, &row_stamp);
      ++result.partitions;
      result.partitions_proven_optimal += r.proven_optimal ? 1 : 0;
    }
  }
  result.objective = CoverageObjective(problem, result.selected, slack_weight);
  return result;
}

}  // namespace longmap::summarization
