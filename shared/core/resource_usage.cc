#include "shared/core/resource_usage.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cmath>

namespace longmap::core {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

TimeNs ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const double clamped = std::clamp(q, 0.0, 1.0);
  const size_t n = values.size();
  const size_t rank = std::max<size_t>(1, static_cast<size_t>(std::ceil(clamped * static_cast<double>(n))));
  const size_t k = std::min(n, rank) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace longmap::core
