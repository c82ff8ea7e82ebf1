#pragma once

// The one interface every live or replayed sensor sits behind (DESIGN.md, drivers/). A source
// pushes timestamped camera frames, IMU measurements and hardware timestamp events into a
// SensorSink; the daemon and `longmap record` only ever see this interface.
//
// Why callbacks and not queues: a V4L2 buffer has to go back to the driver and a libusb callback
// has to return quickly, so a source hands each datum on at once, on its own thread. The consumer
// decides what to buffer: the daemon's sink is an iceoryx publisher (itself a bounded queue with
// a drop policy), the recorder's sink writes files. A second queue in here would double-buffer and
// hide where data is lost; instead a slow sink shows up where it belongs, as sequence gaps that
// the source counts.
//
// Threading contract: each stream calls the sink from exactly one thread, but different streams
// of one source (camera vs IMU) may use different threads, so a sink shared by streams must be
// thread-safe. Sink methods must not block for long and must not call back into the source.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers {

// An 8-bit grey image from one camera of the rig. Whatever the device format (GREY, RAW8, Y16,
// YUYV), the source converts to this; `pixels` holds height * stride bytes.
struct CameraFrame {
  int camera_index = 0;   // index into sensors::Rig::cameras
  core::TimeNs t_ns = 0;  // host CLOCK_MONOTONIC, as precise as the source can make it
  uint64_t sequence = 0;  // per-camera frame counter from the device, extended to 64 bits
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row, >= width
  std::vector<uint8_t> pixels;

  uint8_t At(int x, int y) const { return pixels[static_cast<size_t>(y) * stride + x]; }
};

// One IMU measurement. A device with a combined IMU (EuRoC, replay) sets both parts; the ZR300
// delivers accelerometer and gyroscope as separate, unsynchronised streams, each measurement with
// only one part set (ImuMerger in imu_merger.h combines them).
struct ImuMeasurement {
  core::TimeNs t_ns = 0;  // host CLOCK_MONOTONIC (device clock mapped by clock_mapping.h)
  bool has_accel = false;
  bool has_gyro = false;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, IMU frame
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // angular rate, IMU frame
};

// A hardware timestamp event: the device's record of when a frame was taken or a sync pin fired
// (the ZR300's MOTION_CAM / DEPTH_CAM / GPIO events). Used to give camera frames device time.
struct TimestampEvent {
  enum class Source { kDepthCamera, kFisheyeCamera, kGpio0, kGpio1, kGpio2 };
  Source source = Source::kFisheyeCamera;
  uint64_t frame_number = 0;   // the device's per-source counter, unwrapped
  core::TimeNs device_ns = 0;  // device clock, unwrapped
  core::TimeNs t_ns = 0;       // the same instant on the host clock
};

// Streaming: data arrives as expected. Degraded: the device is open but recently dropped,
// corrupted or stalled. Lost: the device is gone or could not be opened; the source keeps trying
// to reconnect. Stopped: before Start or after Stop.
enum class StreamHealth { kStopped, kStreaming, kDegraded, kLost };
const char* StreamHealthName(StreamHealth health);

struct StreamCounters {
  uint64_t frames = 0;         // data delivered to the sink (frames or IMU samples)
  uint64_t drops = 0;          // data the device produced that was not delivered, any cause
  uint64_t sequence_gaps = 0;  // discontinuities of the device counter; their size is in drops
  uint64_t errors = 0;         // corrupt or short buffers, bad packets, failed system calls
  uint64_t reconnects = 0;     // successful re-opens after the stream was lost
};

struct StreamStatus {
  std::string name;  // "cam0", "accel", "gyro", ...
  StreamHealth health = StreamHealth::kStopped;
  StreamCounters counters;
  std::string last_error;  // the most recent failure, for the operator ("" if none)
};

// A stream whose health differs from what the sink was last told.
struct HealthChange {
  std::string stream;
  StreamHealth health = StreamHealth::kStopped;
};
// The changes of `streams` since `notified` (one entry per stream, as last told to the sink),
// which is updated; sources call it under their lock and tell the sink outside it.
std::vector<HealthChange> TakeHealthChanges(const std::vector<StreamStatus>& streams,
                                            std::vector<StreamHealth>* notified);

class SensorSink {
 public:
  virtual ~SensorSink() = default;
  virtual void OnCameraFrame(CameraFrame&& frame) = 0;
  virtual void OnImu(const ImuMeasurement& measurement) = 0;
  virtual void OnTimestampEvent(const TimestampEvent& /*event*/) {}
  virtual void OnHealthChange(const std::string& /*stream*/, StreamHealth /*health*/) {}
};

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  // Starts the source's threads; data flows to `sink` (not owned, must outlive Stop()). A device
  // that is absent is not an error here: its stream reports kLost and the source keeps trying.
  // Errors are for misuse and invalid options.
  virtual core::Status Start(SensorSink* sink) = 0;
  // Stops streaming, releases the devices and joins every thread. Idempotent.
  virtual void Stop() = 0;
  // Drops the current connection and rediscovers the device (as after an unplug).
  virtual void Reconnect() = 0;
  // A consistent snapshot per stream; callable from any thread.
  virtual std::vector<StreamStatus> Status() const = 0;
};

}  // namespace longmap::drivers
