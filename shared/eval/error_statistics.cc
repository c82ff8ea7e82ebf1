#include "shared/eval/error_statistics.h"

#include <algorithm>
#include <cmath>

namespace longmap::eval {

ErrorStatistics ComputeErrorStatistics(std::vector<double> errors) {
  ErrorStatistics stats;
  stats.count = errors.size();
  if (errors.empty()) return stats;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0;
  double sum_squares = 0.0;
  for (double e : errors) {
    sum += e;
    sum_squares += e * e;
  }
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sum_squares / n);
  double sum_deviations = 0.0;  // two passes: sum_squares / n - mean^2 cancels catastrophically
  for (double e : errors) sum_deviations += (e - stats.mean) * (e - stats.mean);
  stats.std = std::sqrt(sum_deviations / n);
  std::sort(errors.begin(), errors.end());
  const size_t middle = errors.size() / 2;
  stats.median =
      errors.size() % 2 == 1 ? errors[middle] : 0.5 * (errors[middle - 1] + errors[middle]);
  stats.min = errors.front();
  stats.max = errors.back();
  return stats;
}

}  // namespace longmap::eval
