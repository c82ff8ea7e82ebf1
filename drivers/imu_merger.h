#pragma once

// Combines separately delivered accelerometer and gyroscope streams (the ZR300: accel ~250 Hz,
// gyro ~200 Hz, unsynchronised) into sensors::ImuSample at the gyroscope times. The accelerometer
// is interpolated linearly between the two samples bracketing each gyro time,
//     a(t) = a0 + (a1 - a0) (t - t0) / (t1 - t0),   t0 <= t <= t1,
// because the gyro carries the faster-changing signal in VIO propagation and is the one we least
// want to resample. A gyro sample waits until an accel sample at or after its time has arrived;
// it is never extrapolated. Measurements that already carry both parts pass through unchanged.

#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>

#include "drivers/sensor_source.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"

namespace longmap::drivers {

struct ImuMergerOptions {
  // Interpolating across a longer accel gap would invent data: the gyro sample is dropped.
  core::TimeNs max_accel_gap_ns = 50 * core::kNsPerMillisecond;
  // Gyro samples waiting for a later accel sample; beyond this (accel stalled) the oldest go.
  int max_pending_gyro = 64;

  core::Status Validate() const;
};

struct ImuMergerCounters {
  uint64_t emitted = 0;               // samples output, including pass-through
  uint64_t passed_through = 0;        // inputs that already had accel and gyro
  uint64_t dropped_before_accel = 0;  // gyro earlier than the first accel sample
  uint64_t dropped_accel_gap = 0;     // gyro inside an accel gap > max_accel_gap_ns
  uint64_t dropped_out_of_order = 0;  // a stream's time did not increase
  uint64_t dropped_overflow = 0;      // gyro evicted because accel stalled
  uint64_t dropped_empty = 0;         // a measurement with neither part
};

class ImuMerger {
 public:
  // Fails on invalid options (the message names the field and its value).
  static core::Expected<ImuMerger> Create(ImuMergerOptions options = {});

  // Feeds one measurement; appends the samples it completed to *out, in time order.
  void Add(const ImuMeasurement& measurement, std::vector<sensors::ImuSample>* out);
  void Reset();  // forget buffered data (after a reconnect: the streams restart)

  const ImuMergerCounters& counters() const { return counters_; }
  size_t pending_gyro() const { return gyro_.size(); }

 private:
  explicit ImuMerger(ImuMergerOptions options) : options_(options) {}

  struct Stamped {
    core::TimeNs t_ns;
    Eigen::Vector3d value;
  };
  void Drain(std::vector<sensors::ImuSample>* out);

  ImuMergerOptions options_;
  std::deque<Stamped> accel_;  // increasing time; front is the newest sample <= the next gyro
  std::deque<Stamped> gyro_;   // waiting for accel
  core::TimeNs last_accel_ns_ = 0;
  core::TimeNs last_gyro_ns_ = 0;
  bool have_accel_ = false;
  bool have_gyro_ = false;
  ImuMergerCounters counters_;
};

}  // namespace longmap::drivers
