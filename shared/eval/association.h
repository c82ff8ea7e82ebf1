#pragma once

// Which estimated pose is compared with which ground-truth pose.
//
// By timestamp, the rule of the TUM RGB-D benchmark's associate.py: every (gt i, est j) with
// |t_gt_i - t_est_j| <= max_dt is a candidate; candidates are taken in increasing |dt| (ties: the
// earlier gt pose, then the earlier estimate) and kept when neither pose is already paired. So
// each ground-truth pose and each estimate is used at most once, and a pose's partner is its
// nearest neighbour unless that one is closer still to another pose. For regularly sampled
// trajectories this is also what evo's nearest-neighbour search gives; evo may use one pose twice
// across a gap, this rule never does. Pairs come out in ground-truth time order.
//
// By index (KITTI, which has no timestamps): pose i with pose i; the counts must be equal.

#include <cstddef>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/io/trajectory.h"

namespace longmap::eval {

struct AssociatedPair {
  size_t gt_index = 0;
  size_t est_index = 0;
};

struct TimestampAssociationOptions {
  core::TimeNs max_dt_ns = 10 * core::kNsPerMillisecond;  // largest |t_gt - t_est| paired, ns
  core::Status Validate() const;
};

// Sorted by gt time. Any order of poses is accepted (the readers already require increasing t).
std::vector<AssociatedPair> AssociateByTimestamp(const io::Trajectory& gt,
                                                 const io::Trajectory& est,
                                                 const TimestampAssociationOptions& options);
// Fails when the counts differ ("ground truth has N poses, the estimate M").
core::Expected<std::vector<AssociatedPair>> AssociateByIndex(const io::Trajectory& gt,
                                                             const io::Trajectory& est);

}  // namespace longmap::eval
