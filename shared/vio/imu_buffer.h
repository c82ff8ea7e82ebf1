#pragma once

// The raw IMU samples the estimator and its initializer still need, in time order. Both read
// spans of it (the samples of an IMU term, the window of a static start) and integrate them; the
// estimator drops the head once no term, start or re-initialization can reach back that far.

#include <deque>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"
#include "shared/vio/imu_preintegration.h"

namespace longmap::vio {

class ImuBuffer {
 public:
  // Errors (the sample is not kept): a non-finite value, or a time not after the newest sample's.
  core::Status Add(const sensors::ImuSample& sample);

  // What IntegrateRange(t0, t1) needs: the sample in force at t0 (the last one at or before it),
  // then every one inside (t0, t1).
  std::vector<sensors::ImuSample> Between(core::TimeNs t0_ns, core::TimeNs t1_ns) const;
  // The samples with t0 <= t <= t1.
  std::vector<sensors::ImuSample> Within(core::TimeNs t0_ns, core::TimeNs t1_ns) const;
  // The samples from t0 to t1 preintegrated about `from`'s biases.
  ImuPreintegration Preintegrate(core::TimeNs t0_ns, core::TimeNs t1_ns, const NavState& from,
                                 const sensors::ImuNoise& noise) const;

  // Drops the samples before the one in force at keep_from_ns (that one stays).
  void DropBefore(core::TimeNs keep_from_ns);

  bool empty() const { return samples_.empty(); }
  // The oldest sample's time; the buffer must not be empty.
  core::TimeNs front_t_ns() const { return samples_.front().t_ns; }

 private:
  std::deque<sensors::ImuSample> samples_;
};

}  // namespace longmap::vio
