#include "daemon/latency_stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "shared/core/check.h"

namespace longmap::daemon {

double NearestRankPercentile(const std::vector<double>& sorted, double p) {
  LONGMAP_CHECK(!sorted.empty() && p >= 0.0 && p <= 100.0, "percentile of nothing or p outside");
  // rank = ceil(p/100 * n), at least 1.
  const size_t n = sorted.size();
  size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
  rank = std::clamp<size_t>(rank, 1, n);
  return sorted[rank - 1];
}

LatencySummary Summarize(std::vector<double> samples_ms) {
  LatencySummary s;
  s.count = samples_ms.size();
  if (samples_ms.empty()) return s;
  std::sort(samples_ms.begin(), samples_ms.end());
  s.p50_ms = NearestRankPercentile(samples_ms, 50.0);
  s.p90_ms = NearestRankPercentile(samples_ms, 90.0);
  s.p99_ms = NearestRankPercentile(samples_ms, 99.0);
  s.max_ms = samples_ms.back();
  s.mean_ms = std::accumulate(samples_ms.begin(), samples_ms.end(), 0.0) /
              static_cast<double>(samples_ms.size());
  return s;
}

nlohmann::json ToJson(const LatencySummary& s) {
  return {{"count", s.count}, {"p50", s.p50_ms}, {"p90", s.p90_ms},
          {"p99", s.p99_ms},  {"max", s.max_ms}, {"mean", s.mean_ms}};
}

}  // namespace longmap::daemon
