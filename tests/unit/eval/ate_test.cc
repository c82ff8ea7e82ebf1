#include "shared/eval/ate.h"

#include <cmath>

#include <gtest/gtest.h>

namespace longmap::eval {
namespace {

TEST(AteTest, ErrorsAreEuclideanDistancesByHand) {
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  // Offsets (0,0,1), 0, (0,2,0), (3,4,0)/... : errors 1, 0, 2, 5.
  const std::vector<Eigen::Vector3d> est = {{0, 0, 1}, {1, 0, 0}, {2, 2, 0}, {6, 4, 0}};
  const AteResult ate = ComputeAte(gt, est);
  EXPECT_EQ(ate.errors_m, (std::vector<double>{1, 0, 2, 5}));
  EXPECT_EQ(ate.stats_m.count, 4u);
  EXPECT_DOUBLE_EQ(ate.stats_m.rmse, std::sqrt((1.0 + 0.0 + 4.0 + 25.0) / 4.0));
  EXPECT_DOUBLE_EQ(ate.stats_m.mean, 2.0);
  EXPECT_DOUBLE_EQ(ate.stats_m.median, 1.5);
  EXPECT_DOUBLE_EQ(ate.stats_m.std, std::sqrt((1.0 + 4.0 + 0.0 + 9.0) / 4.0));
  EXPECT_DOUBLE_EQ(ate.stats_m.max, 5.0);
  EXPECT_DOUBLE_EQ(ate.stats_m.min, 0.0);
}

}  // namespace
}  // namespace longmap::eval
