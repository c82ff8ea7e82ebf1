#include "daemon/latency_stats.h"

#include <algorithm>
#include <numeric>

#include "shared/core/resource_usage.h"

namespace longmap::daemon {

LatencySummary Summarize(std::vector<double> samples_ms) {
  LatencySummary s;
  s.count = samples_ms.size();
  if (samples_ms.empty()) return s;
  std::sort(samples_ms.begin(), samples_ms.end());
  s.p50_ms = core::Percentile(samples_ms, 0.50);
  s.p90_ms = core::Percentile(samples_ms, 0.90);
  s.p99_ms = core::Percentile(samples_ms, 0.99);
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
