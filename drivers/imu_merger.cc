#include "drivers/imu_merger.h"

#include <string>

#include "shared/core/check.h"

namespace longmap::drivers {

core::Status ImuMergerOptions::Validate() const {
  if (max_accel_gap_ns <= 0) {
    return core::InvalidArgument("ImuMergerOptions.max_accel_gap_ns: expected > 0, got " +
                                 std::to_string(max_accel_gap_ns));
  }
  if (max_pending_gyro < 1) {
    return core::InvalidArgument("ImuMergerOptions.max_pending_gyro: expected >= 1, got " +
                                 std::to_string(max_pending_gyro));
  }
  return core::Status::Ok();
}

core::Expected<ImuMerger> ImuMerger::Create(ImuMergerOptions options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return ImuMerger(options);
}

void ImuMerger::Reset() {
  accel_.clear();
  gyro_.clear();
  have_accel_ = false;
  have_gyro_ = false;
}

void ImuMerger::Add(const ImuMeasurement& m, std::vector<sensors::ImuSample>* out) {
  LONGMAP_CHECK(out != nullptr, "ImuMerger::Add needs an output vector");
  if (m.has_accel && m.has_gyro) {
    sensors::ImuSample sample;
    sample.t_ns = m.t_ns;
    sample.accel_mps2 = m.accel_mps2;
    sample.gyro_radps = m.gyro_radps;
    out->push_back(sample);
    ++counters_.passed_through;
    ++counters_.emitted;
    return;
  }
  if (m.has_accel) {
    if (have_accel_ && m.t_ns <= last_accel_ns_) {
      ++counters_.dropped_out_of_order;
      return;
    }
    have_accel_ = true;
    last_accel_ns_ = m.t_ns;
    accel_.push_back({m.t_ns, m.accel_mps2});
  } else if (m.has_gyro) {
    if (have_gyro_ && m.t_ns <= last_gyro_ns_) {
      ++counters_.dropped_out_of_order;
      return;
    }
    have_gyro_ = true;
    last_gyro_ns_ = m.t_ns;
    gyro_.push_back({m.t_ns, m.gyro_radps});
    if (static_cast<int>(gyro_.size()) > options_.max_pending_gyro) {
      gyro_.pop_front();
      ++counters_.dropped_overflow;
    }
  } else {
    ++counters_.dropped_empty;
    return;
  }
  Drain(out);
}

void ImuMerger::Drain(std::vector<sensors::ImuSample>* out) {
  while (!gyro_.empty()) {
    const Stamped& g = gyro_.front();
    // First accel sample at or after the gyro time.
    size_t i = 0;
    while (i < accel_.size() && accel_[i].t_ns < g.t_ns) ++i;
    if (i == accel_.size()) break;  // wait for a later accel sample
    Eigen::Vector3d accel;
    if (accel_[i].t_ns == g.t_ns) {
      accel = accel_[i].value;
    } else if (i == 0) {
      ++counters_.dropped_before_accel;
      gyro_.pop_front();
      continue;
    } else {
      const Stamped& a0 = accel_[i - 1];
      const Stamped& a1 = accel_[i];
      if (a1.t_ns - a0.t_ns > options_.max_accel_gap_ns) {
        ++counters_.dropped_accel_gap;
        gyro_.pop_front();
        continue;
      }
      const double s =
          static_cast<double>(g.t_ns - a0.t_ns) / static_cast<double>(a1.t_ns - a0.t_ns);
      accel = a0.value + (a1.value - a0.value) * s;
    }
    sensors::ImuSample sample;
    sample.t_ns = g.t_ns;
    sample.accel_mps2 = accel;
    sample.gyro_radps = g.value;
    out->push_back(sample);
    ++counters_.emitted;
    gyro_.pop_front();
  }
  // Keep only the newest accel sample at or before the next gyro time (the left bracket). Before
  // the first gyro sample, keep what could still bracket one: the last max_accel_gap_ns.
  core::TimeNs horizon_ns = 0;
  if (!gyro_.empty()) {
    horizon_ns = gyro_.front().t_ns;
  } else if (have_gyro_) {
    horizon_ns = last_gyro_ns_;
  } else if (!accel_.empty()) {
    horizon_ns = accel_.back().t_ns - options_.max_accel_gap_ns;
  }
  while (accel_.size() >= 2 && accel_[1].t_ns <= horizon_ns) accel_.pop_front();
}

}  // namespace longmap::drivers
