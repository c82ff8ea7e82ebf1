#pragma once

// One V4L2 capture camera as a synchronous state machine: Step() opens the device when due
// (discovered by stable identity, see discovery.h), or polls it and delivers every ready frame.
// It owns no thread (V4l2CameraSource adds one), so tests drive it step by step against a fake
// V4l2Syscalls with a ManualClock.
//
// Open: open(O_RDWR|O_NONBLOCK), QUERYCAP (capture + streaming, metadata nodes skipped),
// ENUM_FMT (best of GREY, Y8, Y800, RAW8, Y16, YUYV), S_FMT (size must be granted as asked: the
// calibration is for that size), S_PARM 1/fps, exposure/gain controls, REQBUFS MMAP 4-8,
// QUERYBUF + mmap + QBUF each, STREAMON.
// Stream: poll, DQBUF until EAGAIN, QBUF each buffer back after copying it out.
// - V4L2_BUF_FLAG_ERROR and bytesused < sizeimage: dropped, counted as errors and drops.
// - A jump of buf.sequence: a gap; the missing frames are drops.
// - Timestamps: the buffer's, if its flags say CLOCK_MONOTONIC; otherwise (unknown clock, or a
//   copied mem2mem stamp) the host clock at dequeue, counted in host_timestamps.
// - EINTR retried, EAGAIN after a wake-up counted and ignored.
// - ENODEV, EIO, POLLERR: the device is gone. STREAMOFF, munmap, close, then rediscover by
//   identity every reconnect_interval_ns (the node may come back under another number). A STREAMON
//   that fails right after power-up is retried the same way.

#include <linux/videodev2.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/clock_mapping.h"
#include "drivers/sensor_source.h"
#include "drivers/v4l2/discovery.h"
#include "drivers/v4l2/syscalls.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::v4l2 {

enum class ExposureControl {
  kV4l2,            // V4L2_CID_EXPOSURE_AUTO = manual, V4L2_CID_EXPOSURE_ABSOLUTE (100 us units)
  kZr300FisheyeXu,  // ZR300 fisheye extension unit 3, selector 3 (uint16); strobe on (selector 1)
};

struct V4l2CameraOptions {
  std::string label = "cam0";  // stream name, as in the rig
  int camera_index = 0;        // CameraFrame::camera_index
  CameraIdentity identity;
  int width = 640;            // px; S_FMT must grant exactly this
  int height = 480;           // px
  double fps = 30.0;          // Hz, requested with S_PARM
  int num_buffers = 4;        // MMAP buffers requested, 4..8
  int poll_timeout_ms = 100;  // one Step waits at most this long
  core::TimeNs reconnect_interval_ns = 500 * core::kNsPerMillisecond;  // between open attempts
  // Health stays kDegraded this long after a drop, corrupt frame or stall.
  core::TimeNs degraded_hold_ns = 1 * core::kNsPerSecond;
  // No frame for this many frame periods while streaming is a stall (degraded).
  double stall_periods = 5.0;
  ExposureControl exposure_control = ExposureControl::kV4l2;
  // -1 keeps the device's setting. Device units: 100 us for kV4l2 (V4L2_CID_EXPOSURE_ABSOLUTE);
  // the XU's raw value for kZr300FisheyeXu (rs.h says ms, unverified; 2..320 from FW 1.27.2.90).
  // Fixed exposure: host-side auto exposure is not implemented.
  int exposure = -1;
  int gain = -1;  // V4L2_CID_GAIN, device units; -1 keeps it

  core::Status Validate() const;
};

// Where the camera finds the system: the syscall seam, the clock, and the sysfs and /dev roots.
struct V4l2Environment {
  V4l2Syscalls* syscalls = nullptr;
  const core::Clock* clock = nullptr;
  std::string sysfs_root = "/sys";
  std::string dev_root = "/dev";
};

struct V4l2CameraStats {
  uint64_t frames = 0;             // delivered
  uint64_t error_buffers = 0;      // V4L2_BUF_FLAG_ERROR while streaming
  uint64_t short_buffers = 0;      // bytesused < sizeimage
  uint64_t sequence_gaps = 0;      // jumps of buf.sequence
  uint64_t missed_frames = 0;      // frames missing in those jumps
  uint64_t cancelled_buffers = 0;  // error buffers handed back while the device went away
  uint64_t eintr = 0;              // interrupted poll/ioctl, retried
  uint64_t eagain = 0;             // woken up but nothing to dequeue
  uint64_t host_timestamps = 0;    // frames stamped at dequeue (buffer clock not monotonic)
  uint64_t unplugs = 0;            // device lost while streaming
  uint64_t reconnects = 0;         // streaming again after a loss
  uint64_t open_failures = 0;      // open attempts that did not reach streaming
  uint64_t syscall_errors = 0;     // other failed calls (control writes, STREAMOFF, ...)
};

// What was negotiated with the device.
struct V4l2Format {
  uint32_t fourcc = 0;
  int width = 0;
  int height = 0;
  int bytes_per_line = 0;
  int size_image = 0;
  double fps = 0.0;  // 0 if the driver cannot set the rate
  int num_buffers = 0;
  std::string device_path;
};

// A node's capabilities and formats, for `longmap devices`.
struct V4l2FormatInfo {
  uint32_t fourcc = 0;
  std::string description;
  std::vector<std::pair<int, int>> sizes;  // discrete sizes (empty for stepwise drivers)
};
struct V4l2NodeInfo {
  std::string driver;
  std::string card;
  std::string bus_info;
  uint32_t device_caps = 0;
  bool is_capture = false;  // video capture + streaming (false for metadata nodes)
  std::vector<V4l2FormatInfo> formats;
};
core::Expected<V4l2NodeInfo> ProbeVideoNode(V4l2Syscalls& syscalls, const std::string& path);

class V4l2Camera {
 public:
  using FrameCallback = std::function<void(CameraFrame&&)>;

  // Fails on invalid options (the message names the field and its value). The environment's
  // pointers must be set and outlive the camera (LONGMAP_CHECK: a programming error). Nothing is
  // opened here: the first Step opens the device.
  static core::Expected<std::unique_ptr<V4l2Camera>> Create(V4l2CameraOptions options,
                                                            V4l2Environment environment);
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // One step: an open attempt if closed and due, otherwise one poll (up to poll_timeout_ms) and
  // every frame that is ready, handed to `on_frame` on this thread. Returns how long the caller
  // may wait before the next step is useful (> 0 while waiting to reconnect), else 0.
  core::TimeNs Step(const FrameCallback& on_frame);
  // Stops streaming and releases the device; the next Step reopens it right away.
  void Close();

  bool streaming() const { return state_ == State::kStreaming; }
  StreamStatus Status() const;
  const V4l2CameraStats& stats() const { return stats_; }
  const V4l2Format& format() const { return format_; }

 private:
  V4l2Camera(V4l2CameraOptions options, V4l2Environment environment);

  enum class State { kClosed, kStreaming, kLost };
  struct Buffer {
    void* data = nullptr;
    size_t length = 0;
  };

  core::Status Open();
  core::Status OpenPath(const std::string& path);
  core::Status Configure();
  void ApplyControls();
  core::Status StartStreaming();
  void Poll(const FrameCallback& on_frame);
  // Returns false when the device is gone.
  bool DequeueAll(const FrameCallback& on_frame, bool draining);
  void HandleBuffer(const v4l2_buffer& buffer, const FrameCallback& on_frame);
  bool Requeue(uint32_t index);
  void Teardown();
  void Lose(const std::string& why);
  void NoteProblem(const std::string& what);
  int Xioctl(unsigned long request, void* arg);  // retries EINTR
  std::string Describe() const;                  // "cam0 (/dev/video2, 8086:0ad0 port 2-1.3)"

  V4l2CameraOptions options_;
  V4l2Environment env_;
  State state_ = State::kClosed;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  bool stream_on_ = false;
  V4l2Format format_;
  WrapUnwrapper sequence_{32};
  bool ever_streamed_ = false;
  core::TimeNs next_attempt_ns_ = 0;
  core::TimeNs last_frame_ns_ = 0;  // host time of the last delivered frame
  core::TimeNs last_problem_ns_ = 0;
  bool had_problem_ = false;
  V4l2CameraStats stats_;
  std::string last_error_;
};

}  // namespace longmap::drivers::v4l2
