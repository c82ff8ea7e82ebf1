#pragma once

// Summary statistics of a set of errors, with the definitions of the TUM benchmark tools and evo
// (numpy): rmse = sqrt(sum e^2 / n), mean = sum e / n, median = the middle value (the mean of the
// two middle values for even n), std = sqrt(sum (e - mean)^2 / n) (population, ddof = 0), min, max.

#include <cstddef>
#include <vector>

namespace longmap::eval {

struct ErrorStatistics {
  size_t count = 0;  // all other fields are 0 when count is 0
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
};

ErrorStatistics ComputeErrorStatistics(std::vector<double> errors);

}  // namespace longmap::eval
