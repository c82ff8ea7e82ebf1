#include "shared/eval/association.h"

#include <gtest/gtest.h>

namespace longmap::eval {
namespace {

constexpr core::TimeNs kMs = core::kNsPerMillisecond;

io::Trajectory AtTimes(const std::vector<core::TimeNs>& times_ns) {
  io::Trajectory trajectory;
  for (core::TimeNs t : times_ns) trajectory.poses.push_back({t, core::SE3(), {}, {}, {}});
  return trajectory;
}

std::vector<std::pair<size_t, size_t>> Pairs(const std::vector<AssociatedPair>& pairs) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const AssociatedPair& p : pairs) out.emplace_back(p.gt_index, p.est_index);
  return out;
}

using P = std::vector<std::pair<size_t, size_t>>;

TEST(AssociationTest, OffsetWithinAndBeyondMaxDt) {
  const io::Trajectory gt = AtTimes({0, 50 * kMs, 100 * kMs});
  const io::Trajectory est = AtTimes({3 * kMs, 53 * kMs, 103 * kMs});
  EXPECT_EQ(Pairs(AssociateByTimestamp(gt, est, {})), (P{{0, 0}, {1, 1}, {2, 2}}));
  EXPECT_TRUE(AssociateByTimestamp(gt, est, {2 * kMs}).empty());
}

TEST(AssociationTest, MaxDtIsInclusive) {
  const io::Trajectory gt = AtTimes({0, 100 * kMs});
  const io::Trajectory est = AtTimes({10 * kMs, 110 * kMs + 1});
  EXPECT_EQ(Pairs(AssociateByTimestamp(gt, est, {10 * kMs})), (P{{0, 0}}));
}

TEST(AssociationTest, GapsLeavePosesUnpaired) {
  // Ground truth at 100 Hz, the estimate at 20 Hz with a gap between 100 and 300 ms and a 1 ms lag.
  std::vector<core::TimeNs> gt_times;
  for (int i = 0; i <= 40; ++i) gt_times.push_back(i * 10 * kMs);
  const io::Trajectory gt = AtTimes(gt_times);
  const io::Trajectory est = AtTimes({1 * kMs, 51 * kMs, 101 * kMs, 301 * kMs, 351 * kMs});
  EXPECT_EQ(Pairs(AssociateByTimestamp(gt, est, {})),
            (P{{0, 0}, {5, 1}, {10, 2}, {30, 3}, {35, 4}}));
}

TEST(AssociationTest, EachEstimateIsUsedOnceByTheClosestPose) {
  // gt at 0 and 8 ms, one estimate at 5 ms: nearest to both, taken by the closer (8 ms, dt 3 ms);
  // a nearest-neighbour search per gt pose would use it twice.
  EXPECT_EQ(Pairs(AssociateByTimestamp(AtTimes({0, 8 * kMs}), AtTimes({5 * kMs}), {})),
            (P{{1, 0}}));
  // And each ground-truth pose once: two estimates around one gt pose.
  EXPECT_EQ(Pairs(AssociateByTimestamp(AtTimes({5 * kMs}), AtTimes({0, 8 * kMs}), {})),
            (P{{0, 1}}));
  // A gt pose whose nearest estimate is taken falls back to its next candidate within max_dt.
  EXPECT_EQ(Pairs(AssociateByTimestamp(AtTimes({0, 8 * kMs}), AtTimes({-9 * kMs, 5 * kMs}), {})),
            (P{{0, 0}, {1, 1}}));
}

TEST(AssociationTest, TiesGoToTheEarlierPose) {
  EXPECT_EQ(Pairs(AssociateByTimestamp(AtTimes({0, 10 * kMs}), AtTimes({5 * kMs}), {})),
            (P{{0, 0}}));
  EXPECT_EQ(Pairs(AssociateByTimestamp(AtTimes({5 * kMs}), AtTimes({0, 10 * kMs}), {})),
            (P{{0, 0}}));
}

TEST(AssociationTest, ByIndex) {
  const io::Trajectory three = AtTimes({0, 1, 2});
  EXPECT_EQ(Pairs(AssociateByIndex(three, three).value()), (P{{0, 0}, {1, 1}, {2, 2}}));
  EXPECT_EQ(AssociateByIndex(three, AtTimes({0, 1})).status().message(),
            "association by index needs equal pose counts: ground truth has 3 poses, the "
            "estimate 2");
}

TEST(AssociationTest, NegativeMaxDtIsInvalid) {
  EXPECT_EQ(TimestampAssociationOptions{-1}.Validate().message(), "max_dt_ns must be >= 0, got -1");
}

}  // namespace
}  // namespace longmap::eval
