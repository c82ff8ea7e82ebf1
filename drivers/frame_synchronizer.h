#pragma once

// Groups the frames of a multi-camera rig (stereo: two) into bundles taken at the same instant,
// and moves them onto the IMU clock with the calibrated offset (Kalibr's timeshift_cam_imu:
// t_imu = t_cam + Rig::time_offset_ns). A bundle is emitted once every camera has a frame within
// `tolerance_ns` of the earliest buffered one; a frame that can no longer be matched (another
// camera has already moved past it) is dropped and counted.

#include <cstdint>
#include <deque>
#include <vector>

#include "drivers/sensor_source.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers {

struct FrameSynchronizerOptions {
  int num_cameras = 2;
  // Frames of one bundle differ by at most this; well under half a frame period (30 Hz: 16 ms)
  // and above the cameras' trigger jitter.
  core::TimeNs tolerance_ns = 2 * core::kNsPerMillisecond;
  // sensors::Rig::time_offset_ns, added to every frame time.
  core::TimeNs time_offset_ns = 0;
  // Frames kept per camera while a partner is missing (a dead camera must not grow memory).
  int max_buffered_per_camera = 8;

  core::Status Validate() const;
};

struct FrameBundle {
  core::TimeNs t_ns = 0;            // cam0's time on the IMU clock
  std::vector<CameraFrame> frames;  // frames[i].camera_index == i, t_ns on the IMU clock
};

struct FrameSynchronizerCounters {
  uint64_t bundles = 0;
  uint64_t unmatched = 0;     // frames dropped for lack of partners
  uint64_t out_of_order = 0;  // a camera's time did not increase
  uint64_t bad_camera = 0;    // camera_index outside [0, num_cameras)
};

class FrameSynchronizer {
 public:
  // Fails on invalid options (the message names the field and its value).
  static core::Expected<FrameSynchronizer> Create(FrameSynchronizerOptions options = {});

  void Add(CameraFrame&& frame, std::vector<FrameBundle>* out);
  void Reset();

  const FrameSynchronizerCounters& counters() const { return counters_; }

 private:
  explicit FrameSynchronizer(FrameSynchronizerOptions options);

  FrameSynchronizerOptions options_;
  std::vector<std::deque<CameraFrame>> buffers_;
  std::vector<core::TimeNs> last_t_ns_;
  std::vector<bool> seen_;
  FrameSynchronizerCounters counters_;
};

}  // namespace longmap::drivers
