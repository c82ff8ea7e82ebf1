#include "shared/vio/imu_buffer.h"

#include <algorithm>
#include <string>

namespace longmap::vio {

core::Status ImuBuffer::Add(const sensors::ImuSample& sample) {
  if (!sample.accel_mps2.allFinite() || !sample.gyro_radps.allFinite()) {
    return core::InvalidArgument("AddImu: non-finite sample at t_ns=" +
                                 std::to_string(sample.t_ns));
  }
  if (!samples_.empty() && sample.t_ns <= samples_.back().t_ns) {
    return core::InvalidArgument("AddImu: t_ns=" + std::to_string(sample.t_ns) +
                                 " is not after the previous sample's " +
                                 std::to_string(samples_.back().t_ns));
  }
  samples_.push_back(sample);
  return core::Status::Ok();
}

std::vector<sensors::ImuSample> ImuBuffer::Between(core::TimeNs t0_ns, core::TimeNs t1_ns) const {
  std::vector<sensors::ImuSample> out;
  auto it =
      std::upper_bound(samples_.begin(), samples_.end(), t0_ns,
                       [](core::TimeNs t, const sensors::ImuSample& s) { return t < s.t_ns; });
  if (it != samples_.begin()) --it;
  for (; it != samples_.end() && it->t_ns < t1_ns; ++it) out.push_back(*it);
  return out;
}

std::vector<sensors::ImuSample> ImuBuffer::Within(core::TimeNs t0_ns, core::TimeNs t1_ns) const {
  std::vector<sensors::ImuSample> out;
  for (const sensors::ImuSample& s : samples_) {
    if (s.t_ns >= t0_ns && s.t_ns <= t1_ns) out.push_back(s);
  }
  return out;
}

ImuPreintegration ImuBuffer::Preintegrate(core::TimeNs t0_ns, core::TimeNs t1_ns,
                                          const NavState& from,
                                          const sensors::ImuNoise& noise) const {
  ImuPreintegration pre(from.gyro_bias, from.accel_bias, noise);
  pre.IntegrateRange(Between(t0_ns, t1_ns), t0_ns, t1_ns);
  return pre;
}

void ImuBuffer::DropBefore(core::TimeNs keep_from_ns) {
  while (samples_.size() > 1 && samples_[1].t_ns <= keep_from_ns) samples_.pop_front();
}

}  // namespace longmap::vio
