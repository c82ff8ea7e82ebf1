#pragma once

// What the process costs, for benchmarks and reports: peak resident memory and CPU time. One
// definition instead of one per benchmark, so every figure we quote means the same thing.

#include <vector>

#include "shared/core/time.h"

namespace longmap::core {

// The process's peak resident set size (getrusage ru_maxrss, MiB). Includes memory-mapped file
// pages while they are resident.
double PeakRssMb();

// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID): what "ms per frame on one core" means
// here, immune to the other processes sharing the machine (not to their cache effects).
TimeNs ThreadCpuNs();

// The nearest-rank percentile: the ceil(q * n)-th smallest value (the smallest for q = 0), so
// every reported figure is a value that actually occurred. q in [0, 1] (clamped); 0 for an
// empty input.
double Percentile(std::vector<double> values, double q);

}  // namespace longmap::core
