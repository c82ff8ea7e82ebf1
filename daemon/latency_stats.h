#pragma once

// Latency samples of one pipeline stage and their summary. Percentiles are nearest-rank
// (core::Percentile: the ceil(q * n)-th smallest sample), so every reported value is a latency
// that actually happened. Samples are kept (8 bytes each: an hour at 20 Hz is 0.6 MB)
// because exact high percentiles need them all.
//
// Thread-safe: one stage thread adds, the reporting thread reads.

#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace longmap::daemon {

struct LatencySummary {
  size_t count = 0;  // all other fields are 0 when count is 0
  double p50_ms = 0.0;
  double p90_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double mean_ms = 0.0;
};

LatencySummary Summarize(std::vector<double> samples_ms);
// {"count", "p50", "p90", "p99", "max", "mean"} in ms.
nlohmann::json ToJson(const LatencySummary& summary);

class LatencyRecorder {
 public:
  void Add(double ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_ms_.push_back(ms);
  }
  LatencySummary Summary() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return daemon::Summarize(samples_ms_);
  }
  size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_ms_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<double> samples_ms_;
};

}  // namespace longmap::daemon
