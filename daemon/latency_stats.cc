#include "daemon/latency_stats.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "shared/core/resource_usage.h"

namespace longmap::daemon {
namespace {

// The nearest rank of core::Percentile: the ceil(q * n)-th smallest of n, 1-based.
uint64_t NearestRank(double q, uint64_t n) {
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto rank = static_cast<uint64_t>(std::ceil(clamped * static_cast<double>(n)));
  return std::clamp<uint64_t>(rank, 1, n);
}

}  // namespace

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

int LatencyRecorder::BinOf(double ms) {
  const double us = std::ceil(ms * 1000.0);
  if (!(us > 0.0)) return 0;  // negative (a clock step) or NaN
  if (us >= std::ldexp(1.0, kMaxExponent + 1)) return kNumBins - 1;
  const auto u = static_cast<uint64_t>(us);
  if (u < static_cast<uint64_t>(kLinearBins)) return static_cast<int>(u);
  const int exponent = std::bit_width(u) - 1;  // u in [2^e, 2^(e+1)), e >= 8
  const int shift = exponent - 7;              // 2^shift us per bin: 128 bins in the octave
  const int sub = static_cast<int>(u >> shift) - kSubBins;
  return kLinearBins + (exponent - 8) * kSubBins + sub;
}

void LatencyRecorder::Add(double ms) {
  const int bin = BinOf(ms);
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_[bin];
  largest_ms_[bin] = counts_[bin] == 1 ? ms : std::max(largest_ms_[bin], ms);
  max_ms_ = count_ == 0 ? ms : std::max(max_ms_, ms);
  ++count_;
  sum_ms_ += ms;
}

double LatencyRecorder::PercentileLocked(double q) const {
  const uint64_t rank = NearestRank(q, count_);
  uint64_t seen = 0;
  for (int b = 0; b < kNumBins; ++b) {
    seen += counts_[b];
    if (seen >= rank) return largest_ms_[b];
  }
  return max_ms_;  // unreachable: the counts add up to count_
}

LatencySummary LatencyRecorder::Summary() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LatencySummary s;
  s.count = count_;
  if (count_ == 0) return s;
  s.p50_ms = PercentileLocked(0.50);
  s.p90_ms = PercentileLocked(0.90);
  s.p99_ms = PercentileLocked(0.99);
  s.max_ms = max_ms_;
  s.mean_ms = sum_ms_ / static_cast<double>(count_);
  return s;
}

size_t LatencyRecorder::count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_;
}

}  // namespace longmap::daemon
