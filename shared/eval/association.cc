#include "shared/eval/association.h"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace longmap::eval {

core::Status TimestampAssociationOptions::Validate() const {
  if (max_dt_ns < 0) {
    return core::InvalidArgument("max_dt_ns must be >= 0, got " + std::to_string(max_dt_ns));
  }
  return core::Status::Ok();
}

std::vector<AssociatedPair> AssociateByTimestamp(const io::Trajectory& gt,
                                                 const io::Trajectory& est,
                                                 const TimestampAssociationOptions& options) {
  LONGMAP_CHECK(options.Validate().ok(), options.Validate().ToString());
  // Estimates in time order, so that each gt pose finds its candidates by binary search.
  std::vector<size_t> est_order(est.poses.size());
  std::iota(est_order.begin(), est_order.end(), size_t{0});
  std::stable_sort(est_order.begin(), est_order.end(),
                   [&](size_t a, size_t b) { return est.poses[a].t_ns < est.poses[b].t_ns; });
  const auto est_time = [&](size_t k) { return est.poses[est_order[k]].t_ns; };

  struct Candidate {
    core::TimeNs abs_dt_ns;
    core::TimeNs t_gt_ns;
    core::TimeNs t_est_ns;
    size_t gt_index;
    size_t est_index;
  };
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < gt.poses.size(); ++i) {
    const core::TimeNs t = gt.poses[i].t_ns;
    size_t lo = 0, hi = est_order.size();  // first estimate with t_est >= t - max_dt
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (est_time(mid) < t - options.max_dt_ns)
        lo = mid + 1;
      else
        hi = mid;
    }
    for (size_t k = lo; k < est_order.size() && est_time(k) <= t + options.max_dt_ns; ++k) {
      const core::TimeNs dt = est_time(k) - t;
      candidates.push_back({dt < 0 ? -dt : dt, t, est_time(k), i, est_order[k]});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.abs_dt_ns, a.t_gt_ns, a.t_est_ns, a.gt_index, a.est_index) <
           std::tie(b.abs_dt_ns, b.t_gt_ns, b.t_est_ns, b.gt_index, b.est_index);
  });

  std::vector<bool> gt_used(gt.poses.size(), false);
  std::vector<bool> est_used(est.poses.size(), false);
  std::vector<AssociatedPair> pairs;
  for (const Candidate& c : candidates) {
    if (gt_used[c.gt_index] || est_used[c.est_index]) continue;
    gt_used[c.gt_index] = true;
    est_used[c.est_index] = true;
    pairs.push_back({c.gt_index, c.est_index});
  }
  std::sort(pairs.begin(), pairs.end(), [&](const AssociatedPair& a, const AssociatedPair& b) {
    return std::make_pair(gt.poses[a.gt_index].t_ns, a.gt_index) <
           std::make_pair(gt.poses[b.gt_index].t_ns, b.gt_index);
  });
  return pairs;
}

core::Expected<std::vector<AssociatedPair>> AssociateByIndex(const io::Trajectory& gt,
                                                             const io::Trajectory& est) {
  if (gt.poses.size() != est.poses.size()) {
    return core::InvalidArgument("association by index needs equal pose counts: ground truth has " +
                                 std::to_string(gt.poses.size()) + " poses, the estimate " +
                                 std::to_string(est.poses.size()));
  }
  std::vector<AssociatedPair> pairs(gt.poses.size());
  for (size_t i = 0; i < pairs.size(); ++i) pairs[i] = {i, i};
  return pairs;
}

}  // namespace longmap::eval
