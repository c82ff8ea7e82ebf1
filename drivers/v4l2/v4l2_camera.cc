#include "drivers/v4l2/v4l2_camera.h"

#include <fcntl.h>
#include <linux/usb/video.h>
#include <linux/uvcvideo.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "drivers/v4l2/pixel_format.h"
#include "shared/core/check.h"
#include "shared/core/log.h"

namespace longmap::drivers::v4l2 {
namespace {

std::string Errno(int e) {
  return std::string(std::strerror(e)) + " (errno " + std::to_string(e) + ")";
}

std::string Hex(uint32_t v) {
  char s[16];
  std::snprintf(s, sizeof(s), "0x%08x", v);
  return s;
}

// The ZR300 fisheye extension unit (zr300.md §1): unit 3; selectors 1 strobe, 3 exposure.
constexpr uint8_t kZr300FisheyeXuUnit = 3;
constexpr uint8_t kZr300XuStrobe = 1;
constexpr uint8_t kZr300XuExposure = 3;

int IoctlRetry(V4l2Syscalls& sys, int fd, unsigned long request, void* arg, uint64_t* eintr) {
  int r;
  while ((r = sys.Ioctl(fd, request, arg)) < 0 && errno == EINTR) {
    if (eintr != nullptr) ++*eintr;
  }
  return r;
}

uint32_t EffectiveCaps(const v4l2_capability& cap) {
  return (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
}

bool IsStreamingCapture(uint32_t caps) {
  return (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
}

}  // namespace

core::Status V4l2CameraOptions::Validate() const {
  auto bad = [this](const std::string& field, const std::string& expected, const std::string& got) {
    return core::InvalidArgument("camera '" + label + "': field '" + field + "': expected " +
                                 expected + ", got " + got);
  };
  if (label.empty()) return core::InvalidArgument("camera: field 'label': expected a name, got ''");
  if (identity.usb_vendor_id == 0 && identity.device_path.empty()) {
    return bad("identity", "a USB vendor:product id or a device path", "neither");
  }
  if (width <= 0) return bad("width", "> 0", std::to_string(width));
  if (height <= 0) return bad("height", "> 0", std::to_string(height));
  if (!(fps > 0.0 && fps <= 1000.0)) return bad("fps", "in (0, 1000]", std::to_string(fps));
  if (num_buffers < 4 || num_buffers > 8) {
    return bad("num_buffers", "in [4, 8]", std::to_string(num_buffers));
  }
  if (poll_timeout_ms < 0) return bad("poll_timeout_ms", ">= 0", std::to_string(poll_timeout_ms));
  if (reconnect_interval_ns <= 0) {
    return bad("reconnect_interval_ns", "> 0", std::to_string(reconnect_interval_ns));
  }
  if (degraded_hold_ns < 0)
    return bad("degraded_hold_ns", ">= 0", std::to_string(degraded_hold_ns));
  if (!(stall_periods > 0.0)) return bad("stall_periods", "> 0", std::to_string(stall_periods));
  if (exposure < -1 || exposure > 65535) {
    return bad("exposure", "-1 (keep) or in [0, 65535]", std::to_string(exposure));
  }
  if (gain < -1) return bad("gain", "-1 (keep) or >= 0", std::to_string(gain));
  return core::Status::Ok();
}

core::Expected<V4l2NodeInfo> ProbeVideoNode(V4l2Syscalls& sys, const std::string& path) {
  const int fd = sys.Open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return core::IoError("open " + path + ": " + Errno(errno));
  V4l2NodeInfo info;
  v4l2_capability cap{};
  if (IoctlRetry(sys, fd, VIDIOC_QUERYCAP, &cap, nullptr) < 0) {
    const int e = errno;
    sys.Close(fd);
    return core::IoError(path + ": VIDIOC_QUERYCAP: " + Errno(e));
  }
  info.driver = reinterpret_cast<const char*>(cap.driver);
  info.card = reinterpret_cast<const char*>(cap.card);
  info.bus_info = reinterpret_cast<const char*>(cap.bus_info);
  info.device_caps = EffectiveCaps(cap);
  info.is_capture = IsStreamingCapture(info.device_caps);
  for (uint32_t i = 0; info.is_capture; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (IoctlRetry(sys, fd, VIDIOC_ENUM_FMT, &desc, nullptr) < 0) break;
    V4l2FormatInfo format;
    format.fourcc = desc.pixelformat;
    format.description = reinterpret_cast<const char*>(desc.description);
    for (uint32_t j = 0;; ++j) {
      v4l2_frmsizeenum size{};
      size.index = j;
      size.pixel_format = desc.pixelformat;
      if (IoctlRetry(sys, fd, VIDIOC_ENUM_FRAMESIZES, &size, nullptr) < 0 ||
          size.type != V4L2_FRMSIZE_TYPE_DISCRETE) {
        break;
      }
      format.sizes.emplace_back(size.discrete.width, size.discrete.height);
    }
    info.formats.push_back(std::move(format));
  }
  sys.Close(fd);
  return info;
}

core::Expected<std::unique_ptr<V4l2Camera>> V4l2Camera::Create(V4l2CameraOptions options,
                                                              V4l2Environment environment) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<V4l2Camera>(new V4l2Camera(std::move(options), std::move(environment)));
}

V4l2Camera::V4l2Camera(V4l2CameraOptions options, V4l2Environment environment)
    : options_(std::move(options)), env_(std::move(environment)) {
  LONGMAP_CHECK(env_.syscalls != nullptr && env_.clock != nullptr,
                "V4l2Camera needs a syscall layer and a clock");
}

V4l2Camera::~V4l2Camera() { Teardown(); }

std::string V4l2Camera::Describe() const {
  if (options_.identity.usb_vendor_id == 0)
    return options_.label + " (" + options_.identity.device_path + ")";
  std::string s = options_.label + " (";
  if (!format_.device_path.empty()) s += format_.device_path + ", ";
  return s + options_.identity.ToString() + ")";
}

int V4l2Camera::Xioctl(unsigned long request, void* arg) {
  return IoctlRetry(*env_.syscalls, fd_, request, arg, &stats_.eintr);
}

core::TimeNs V4l2Camera::Step(const FrameCallback& on_frame) {
  const core::TimeNs now_ns = env_.clock->NowNs();
  if (state_ == State::kStreaming) {
    Poll(on_frame);
    return 0;
  }
  if (now_ns < next_attempt_ns_) return next_attempt_ns_ - now_ns;
  const core::Status status = Open();
  if (status.ok()) {
    if (ever_streamed_) {
      ++stats_.reconnects;
      LONGMAP_LOG_INFO("{}: streaming again", Describe());
    }
    ever_streamed_ = true;
    state_ = State::kStreaming;
    last_frame_ns_ = now_ns;
    return 0;
  }
  ++stats_.open_failures;
  // Repeating the same failure every half second would flood the log.
  if (status.message() != last_error_) LONGMAP_LOG_WARN("{}", status.message());
  last_error_ = status.message();
  state_ = State::kLost;
  next_attempt_ns_ = now_ns + options_.reconnect_interval_ns;
  return options_.reconnect_interval_ns;
}

void V4l2Camera::Close() {
  Teardown();
  state_ = State::kClosed;
  next_attempt_ns_ = 0;
}

core::Status V4l2Camera::Open() {
  std::vector<std::string> paths;
  if (options_.identity.usb_vendor_id == 0) {
    paths.push_back(options_.identity.device_path);
  } else {
    for (const UsbVideoNode& node : ListUsbVideoNodes(env_.sysfs_root, env_.dev_root)) {
      if (Matches(options_.identity, node)) paths.push_back(node.device_path);
    }
    if (paths.empty()) {
      return core::NotFound("camera '" + options_.label + "': no video node matches " +
                            options_.identity.ToString() + " under " + env_.sysfs_root +
                            "/class/video4linux");
    }
  }
  core::Status last;
  for (const std::string& path : paths) {
    last = OpenPath(path);
    if (last.ok()) return last;
  }
  return last;
}

core::Status V4l2Camera::OpenPath(const std::string& path) {
  format_ = V4l2Format{};
  format_.device_path = path;
  fd_ = env_.syscalls->Open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    const int e = errno;
    std::string hint;
    if (e == EACCES)
      hint = " (is the user in group 'video'? see config/udev/99-longmap-zr300.rules)";
    return core::IoError(Describe() + ": open: " + Errno(e) + hint);
  }
  v4l2_capability cap{};
  if (Xioctl(VIDIOC_QUERYCAP, &cap) < 0) {
    const int e = errno;
    Teardown();
    return core::IoError(Describe() + ": VIDIOC_QUERYCAP: " + Errno(e));
  }
  const uint32_t caps = EffectiveCaps(cap);
  if (!IsStreamingCapture(caps)) {
    Teardown();
    return core::Unsupported(Describe() + ": not a streaming video capture node (device_caps " +
                             Hex(caps) +
                             ((caps & V4L2_CAP_META_CAPTURE) ? ", a metadata node)" : ")"));
  }
  core::Status status = Configure();
  if (status.ok()) {
    ApplyControls();
    status = StartStreaming();
  }
  if (!status.ok()) Teardown();
  return status;
}

core::Status V4l2Camera::Configure() {
  uint32_t best = 0;
  std::string offered;
  for (uint32_t i = 0;; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (Xioctl(VIDIOC_ENUM_FMT, &desc) < 0) {
      if (errno == EINVAL) break;  // the end of the list
      return core::IoError(Describe() + ": VIDIOC_ENUM_FMT: " + Errno(errno));
    }
    offered += (offered.empty() ? "" : ", ") + FourCcToString(desc.pixelformat);
    const int rank = FormatPreference(desc.pixelformat);
    if (rank >= 0 && (best == 0 || rank < FormatPreference(best))) best = desc.pixelformat;
  }
  if (best == 0) {
    return core::Unsupported(
        Describe() + ": no accepted pixel format (offers: " + (offered.empty() ? "none" : offered) +
        "; expected GREY, Y8, Y800, RAW8, Y16 or YUYV). A ZR300 fisheye with an empty list needs "
        "Intel's patched uvcvideo module");
  }

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = options_.width;
  fmt.fmt.pix.height = options_.height;
  fmt.fmt.pix.pixelformat = best;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (Xioctl(VIDIOC_S_FMT, &fmt) < 0) {
    return core::IoError(Describe() + ": VIDIOC_S_FMT " + FourCcToString(best) + ": " +
                         Errno(errno));
  }
  // Drivers adjust requests silently; the calibration is for one size, so anything else is wrong.
  if (static_cast<int>(fmt.fmt.pix.width) != options_.width ||
      static_cast<int>(fmt.fmt.pix.height) != options_.height || fmt.fmt.pix.pixelformat != best) {
    return core::Unsupported(Describe() + ": asked for " + std::to_string(options_.width) + "x" +
                             std::to_string(options_.height) + " " + FourCcToString(best) +
                             ", the driver granted " + std::to_string(fmt.fmt.pix.width) + "x" +
                             std::to_string(fmt.fmt.pix.height) + " " +
                             FourCcToString(fmt.fmt.pix.pixelformat));
  }
  const int min_stride = options_.width * BytesPerPixel(best);
  format_.fourcc = best;
  format_.width = options_.width;
  format_.height = options_.height;
  format_.bytes_per_line = fmt.fmt.pix.bytesperline ? fmt.fmt.pix.bytesperline : min_stride;
  format_.size_image =
      fmt.fmt.pix.sizeimage ? fmt.fmt.pix.sizeimage : format_.bytes_per_line * options_.height;
  if (format_.bytes_per_line < min_stride ||
      format_.size_image < format_.bytes_per_line * (options_.height - 1) + min_stride) {
    return core::Unsupported(Describe() + ": driver reports bytesperline " +
                             std::to_string(format_.bytes_per_line) + " and sizeimage " +
                             std::to_string(format_.size_image) + ", too small for the image");
  }

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator =
        static_cast<uint32_t>(std::llround(options_.fps * 1000.0));
    if (Xioctl(VIDIOC_S_PARM, &parm) < 0) {
      return core::IoError(Describe() + ": VIDIOC_S_PARM " + std::to_string(options_.fps) +
                           " fps: " + Errno(errno));
    }
    const v4l2_fract& t = parm.parm.capture.timeperframe;
    format_.fps = t.numerator ? static_cast<double>(t.denominator) / t.numerator : 0.0;
  }
  return core::Status::Ok();
}

void V4l2Camera::ApplyControls() {
  // A control that does not take is worth a warning, not a dead camera.
  auto set_ctrl = [this](uint32_t id, int32_t value, const char* name) {
    v4l2_control ctrl{};
    ctrl.id = id;
    ctrl.value = value;
    if (Xioctl(VIDIOC_S_CTRL, &ctrl) < 0) {
      ++stats_.syscall_errors;
      last_error_ =
          Describe() + ": setting " + name + " = " + std::to_string(value) + ": " + Errno(errno);
      LONGMAP_LOG_WARN("{}", last_error_);
    }
  };
  auto set_xu = [this](uint8_t selector, uint16_t value, uint16_t size, const char* name) {
    uint8_t data[2] = {static_cast<uint8_t>(value & 0xff), static_cast<uint8_t>(value >> 8)};
    uvc_xu_control_query query{};
    query.unit = kZr300FisheyeXuUnit;
    query.selector = selector;
    query.query = UVC_SET_CUR;
    query.size = size;
    query.data = data;
    if (Xioctl(UVCIOC_CTRL_QUERY, &query) < 0) {
      ++stats_.syscall_errors;
      last_error_ =
          Describe() + ": setting XU " + name + " = " + std::to_string(value) + ": " + Errno(errno);
      LONGMAP_LOG_WARN("{}", last_error_);
    }
  };
  if (options_.exposure_control == ExposureControl::kZr300FisheyeXu) {
    // Strobe aligns the fisheye with the motion module's clock domain (rs.h, maplab_realsense).
    set_xu(kZr300XuStrobe, 1, 1, "strobe");
    if (options_.exposure >= 0) {
      set_xu(kZr300XuExposure, static_cast<uint16_t>(options_.exposure), 2, "exposure");
    }
  } else if (options_.exposure >= 0) {
    set_ctrl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "exposure_auto");
    set_ctrl(V4L2_CID_EXPOSURE_ABSOLUTE, options_.exposure, "exposure_absolute");
  }
  if (options_.gain >= 0) set_ctrl(V4L2_CID_GAIN, options_.gain, "gain");
}

core::Status V4l2Camera::StartStreaming() {
  v4l2_requestbuffers req{};
  req.count = options_.num_buffers;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(VIDIOC_REQBUFS, &req) < 0) {
    return core::IoError(Describe() + ": VIDIOC_REQBUFS: " + Errno(errno));
  }
  if (req.count < 2) {
    return core::Unsupported(Describe() + ": the driver granted " + std::to_string(req.count) +
                             " buffers, expected at least 2");
  }
  buffers_.assign(req.count, Buffer{});
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (Xioctl(VIDIOC_QUERYBUF, &buf) < 0) {
      return core::IoError(Describe() + ": VIDIOC_QUERYBUF " + std::to_string(i) + ": " +
                           Errno(errno));
    }
    void* data =
        env_.syscalls->Mmap(buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (data == MAP_FAILED) {
      return core::IoError(Describe() + ": mmap buffer " + std::to_string(i) + ": " + Errno(errno));
    }
    buffers_[i] = {data, buf.length};
    if (Xioctl(VIDIOC_QBUF, &buf) < 0) {
      return core::IoError(Describe() + ": VIDIOC_QBUF " + std::to_string(i) + ": " + Errno(errno));
    }
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_STREAMON, &type) < 0) {
    // Right after power-up this fails transiently; the reconnect timer retries it.
    return core::IoError(Describe() + ": VIDIOC_STREAMON: " + Errno(errno));
  }
  stream_on_ = true;
  format_.num_buffers = static_cast<int>(req.count);
  sequence_.Reset();
  return core::Status::Ok();
}

void V4l2Camera::Teardown() {
  if (fd_ < 0) return;
  // On an unplugged device these fail with ENODEV; they are still the right order on a live one.
  if (stream_on_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    Xioctl(VIDIOC_STREAMOFF, &type);
  }
  for (Buffer& b : buffers_) {
    if (b.data != nullptr) env_.syscalls->Munmap(b.data, b.length);
  }
  if (!buffers_.empty()) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    Xioctl(VIDIOC_REQBUFS, &req);
  }
  env_.syscalls->Close(fd_);
  fd_ = -1;
  buffers_.clear();
  stream_on_ = false;
}

void V4l2Camera::Lose(const std::string& why) {
  if (state_ == State::kStreaming) ++stats_.unplugs;
  last_error_ = Describe() + ": " + why;
  LONGMAP_LOG_WARN("{}; rediscovering", last_error_);
  Teardown();
  state_ = State::kLost;
  next_attempt_ns_ = env_.clock->NowNs() + options_.reconnect_interval_ns;
}

void V4l2Camera::NoteProblem(const std::string& what) {
  had_problem_ = true;
  last_problem_ns_ = env_.clock->NowNs();
  LONGMAP_LOG_DEBUG("{}: {}", options_.label, what);
}

void V4l2Camera::Poll(const FrameCallback& on_frame) {
  pollfd p{};
  p.fd = fd_;
  p.events = POLLIN;
  const int r = env_.syscalls->Poll(&p, 1, options_.poll_timeout_ms);
  if (r < 0) {
    if (errno == EINTR) {
      ++stats_.eintr;
      return;
    }
    Lose("poll: " + Errno(errno));
    return;
  }
  if (r == 0) return;
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    // vb2 raises POLLERR once the queue is in error (uvcvideo: on disconnect). Whatever can still
    // be dequeued is taken; the cancelled buffers are counted apart from real corruption.
    DequeueAll(on_frame, /*draining=*/true);
    Lose("poll reported POLLERR");
    return;
  }
  if (p.revents & POLLIN) DequeueAll(on_frame, /*draining=*/false);
}

bool V4l2Camera::DequeueAll(const FrameCallback& on_frame, bool draining) {
  // At most one round of buffers per step, so a flood cannot starve the caller.
  const size_t rounds = buffers_.size();
  for (size_t n = 0; n < rounds; ++n) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (Xioctl(VIDIOC_DQBUF, &buf) < 0) {
      const int e = errno;
      if (draining) return false;
      if (e == EAGAIN) {
        if (n == 0) ++stats_.eagain;
        return true;
      }
      Lose("VIDIOC_DQBUF: " + Errno(e));
      return false;
    }
    if (buf.index >= buffers_.size()) {
      ++stats_.syscall_errors;
      Lose("VIDIOC_DQBUF returned buffer index " + std::to_string(buf.index) + " of " +
           std::to_string(buffers_.size()));
      return false;
    }
    if (draining) {
      if (buf.flags & V4L2_BUF_FLAG_ERROR) {
        ++stats_.cancelled_buffers;
      } else {
        HandleBuffer(buf, on_frame);
      }
      continue;
    }
    HandleBuffer(buf, on_frame);
    if (!Requeue(buf.index)) return false;
  }
  return true;
}

bool V4l2Camera::Requeue(uint32_t index) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = index;
  if (Xioctl(VIDIOC_QBUF, &buf) < 0) {
    Lose("VIDIOC_QBUF: " + Errno(errno));
    return false;
  }
  return true;
}

void V4l2Camera::HandleBuffer(const v4l2_buffer& buf, const FrameCallback& on_frame) {
  const bool had_sequence = sequence_.initialized();
  const int64_t previous = sequence_.last();
  const int64_t sequence = sequence_.Unwrap(buf.sequence);
  if (had_sequence && sequence > previous + 1) {
    ++stats_.sequence_gaps;
    stats_.missed_frames += static_cast<uint64_t>(sequence - previous - 1);
    NoteProblem("sequence jumped from " + std::to_string(previous) + " to " +
                std::to_string(sequence));
  }
  if (buf.flags & V4L2_BUF_FLAG_ERROR) {
    ++stats_.error_buffers;
    NoteProblem("buffer " + std::to_string(sequence) + " flagged V4L2_BUF_FLAG_ERROR");
    return;
  }
  if (buf.bytesused < static_cast<uint32_t>(format_.size_image)) {
    ++stats_.short_buffers;
    NoteProblem("buffer " + std::to_string(sequence) + " has " + std::to_string(buf.bytesused) +
                " of " + std::to_string(format_.size_image) + " bytes");
    return;
  }
  CameraFrame frame;
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    frame.t_ns = static_cast<core::TimeNs>(buf.timestamp.tv_sec) * core::kNsPerSecond +
                 static_cast<core::TimeNs>(buf.timestamp.tv_usec) * core::kNsPerMicrosecond;
  } else {
    // An unknown clock (or a copied mem2mem stamp) cannot be compared with the IMU: use ours.
    frame.t_ns = env_.clock->NowNs();
    ++stats_.host_timestamps;
  }
  frame.camera_index = options_.camera_index;
  frame.sequence = static_cast<uint64_t>(sequence);
  frame.width = format_.width;
  frame.height = format_.height;
  frame.stride = format_.width;
  const Buffer& b = buffers_[buf.index];
  const core::Status converted =
      ConvertToGrey8(format_.fourcc, static_cast<const uint8_t*>(b.data),
                     std::min<size_t>(b.length, buf.bytesused), format_.width, format_.height,
                     format_.bytes_per_line, &frame.pixels);
  if (!converted.ok()) {
    ++stats_.syscall_errors;
    NoteProblem(converted.message());
    return;
  }
  ++stats_.frames;
  last_frame_ns_ = env_.clock->NowNs();
  on_frame(std::move(frame));
}

StreamStatus V4l2Camera::Status() const {
  StreamStatus status;
  status.name = options_.label;
  status.last_error = last_error_;
  const core::TimeNs now_ns = env_.clock->NowNs();
  switch (state_) {
    case State::kClosed:
      status.health = StreamHealth::kStopped;
      break;
    case State::kLost:
      status.health = StreamHealth::kLost;
      break;
    case State::kStreaming: {
      const auto stall_ns = static_cast<core::TimeNs>(options_.stall_periods * 1e9 / options_.fps);
      const bool recent_problem =
          had_problem_ && now_ns - last_problem_ns_ < options_.degraded_hold_ns;
      status.health = recent_problem || now_ns - last_frame_ns_ > stall_ns
                          ? StreamHealth::kDegraded
                          : StreamHealth::kStreaming;
      break;
    }
  }
  status.counters.frames = stats_.frames;
  status.counters.drops = stats_.missed_frames + stats_.error_buffers + stats_.short_buffers;
  status.counters.sequence_gaps = stats_.sequence_gaps;
  status.counters.errors = stats_.error_buffers + stats_.short_buffers + stats_.syscall_errors;
  status.counters.reconnects = stats_.reconnects;
  return status;
}

}  // namespace longmap::drivers::v4l2
