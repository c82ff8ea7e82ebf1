#pragma once

// Latency of one pipeline stage and its summary, in fixed memory: the daemon runs for months, so
// it keeps a histogram of its latencies, not the samples.
//
// LatencyRecorder bins each sample (ms, rounded up to whole microseconds) into a log-linear
// histogram: 1 us bins below 256 us, then kSubBins = 128 bins per power of two up to 2^24 us
// (16.8 s), so a bin is never wider than 1/128 (0.8%) of the values in it; the last bin is open
// ([16.71 s, inf)). Each bin keeps its count and its largest sample. Percentiles are nearest-rank
// (the ceil(q * n)-th smallest sample, as core::Percentile) at bin resolution: the reported value
// is the largest sample in the bin that holds the exact percentile p, so it is a latency that
// actually happened, never below p, and above it by less than one bin width (1 us below 0.256 ms,
// else at most p / 128, + 1 us of rounding). max, mean and count are exact. 2304 bins of 16
// bytes: 36 KB per recorder, whatever the run time.
//
// Thread-safe: one stage thread adds, the reporting thread reads.

#include <array>
#include <cstddef>
#include <cstdint>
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

// The exact summary of a finite sample set (every sample kept: for bounded sets only, e.g. the
// `count` pose latencies of `longmap echo`; the daemon uses LatencyRecorder).
LatencySummary Summarize(std::vector<double> samples_ms);
// {"count", "p50", "p90", "p99", "max", "mean"} in ms.
nlohmann::json ToJson(const LatencySummary& summary);

class LatencyRecorder {
 public:
  static constexpr int kSubBins = 128;              // bins per power of two above 256 us
  static constexpr int kLinearBins = 2 * kSubBins;  // 1 us each: [0, 256) us
  static constexpr int kMaxExponent = 23;           // the last octave is [2^23, 2^24) us
  static constexpr int kNumBins = kLinearBins + (kMaxExponent - 7) * kSubBins;

  void Add(double ms);
  LatencySummary Summary() const;
  size_t count() const;

  // The bin of a latency (exposed for the resolution test).
  static int BinOf(double ms);

 private:
  double PercentileLocked(double q) const;  // mutex_ held, count_ > 0

  mutable std::mutex mutex_;
  std::array<uint64_t, kNumBins> counts_{};
  std::array<double, kNumBins> largest_ms_{};  // the largest sample of each bin
  uint64_t count_ = 0;
  double sum_ms_ = 0.0;
  double max_ms_ = 0.0;
};

}  // namespace longmap::daemon
