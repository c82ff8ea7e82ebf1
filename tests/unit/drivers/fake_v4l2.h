#pragma once

// A fake V4L2 kernel behind the V4l2Syscalls seam. Each device node has a script of events that
// Poll() plays one at a time: a frame lands in the oldest queued buffer, poll or DQBUF is
// interrupted, a wake-up finds nothing, or the device is unplugged (uvcvideo: queued buffers come
// back flagged V4L2_BUF_FLAG_ERROR, poll reports POLLERR, then DQBUF fails with EIO and every
// other call with ENODEV). No call ever blocks.

#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "drivers/v4l2/syscalls.h"

namespace longmap::drivers::v4l2::testing {

struct FakeEvent {
  enum class Kind { kFrame, kPollEintr, kDqbufEintr, kSpuriousWake, kUnplug };
  Kind kind = Kind::kFrame;
  uint32_t sequence = 0;
  int64_t t_ns = 0;         // buffer timestamp (microsecond resolution, as the kernel's)
  bool error_flag = false;  // V4L2_BUF_FLAG_ERROR
  bool monotonic = true;    // else V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN
  int64_t bytesused = -1;   // -1: the full sizeimage
  uint8_t fill = 0;         // grey of pixel (x, y) is (fill + x + y) & 0xff

  static FakeEvent Frame(uint32_t seq, int64_t t_ns, uint8_t fill = 0) {
    FakeEvent e;
    e.sequence = seq;
    e.t_ns = t_ns;
    e.fill = fill;
    return e;
  }
  static FakeEvent Of(Kind kind) {
    FakeEvent e;
    e.kind = kind;
    return e;
  }
};

struct FakeNode {
  uint32_t device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<uint32_t> formats;  // fourccs offered by ENUM_FMT
  int native_width = 640;         // S_FMT grants only this size
  int native_height = 480;
  int stride_padding = 0;  // bytesperline = width * bpp + padding
  bool can_set_rate = true;
  std::deque<FakeEvent> script;
};

class FakeV4l2 final : public V4l2Syscalls {
 public:
  void AddNode(const std::string& path, FakeNode node) {
    Device device;
    device.node = std::move(node);
    nodes_[path] = std::move(device);
  }
  void RemoveNode(const std::string& path) { nodes_.erase(path); }

  int Open(const char* path, int flags) override;
  int Close(int fd) override;
  int Ioctl(int fd, unsigned long request, void* arg) override;
  void* Mmap(size_t length, int prot, int flags, int fd, off_t offset) override;
  int Munmap(void* address, size_t length) override;
  int Poll(pollfd* fds, nfds_t count, int timeout_ms) override;

  int open_fds() const { return static_cast<int>(fds_.size()); }
  int mapped() const { return mapped_; }
  int streamoff_calls() const { return streamoff_calls_; }
  // V4L2 control id -> last value; UVC XU selector -> last value written.
  const std::map<uint32_t, int32_t>& controls() const { return controls_; }
  const std::map<uint8_t, uint32_t>& xu_writes() const { return xu_writes_; }
  double fps(const std::string& path) const;

 private:
  struct Buffer {
    std::vector<uint8_t> data;
    bool queued = false;
    v4l2_buffer done{};
  };
  struct Device {
    FakeNode node;
    bool unplugged = false;
    bool streaming = false;
    bool dqbuf_eintr = false;
    uint32_t fourcc = 0;
    int width = 0, height = 0, bytes_per_line = 0, size_image = 0;
    v4l2_fract timeperframe{1, 30};
    std::vector<Buffer> buffers;
    std::deque<uint32_t> queued;  // buffer indices, oldest first
    std::deque<uint32_t> done;
  };
  Device* DeviceOf(int fd);
  void Fill(Device& d, Buffer& b, const FakeEvent& e);

  std::map<std::string, Device> nodes_;
  std::map<int, std::string> fds_;
  int next_fd_ = 10;
  int mapped_ = 0;
  int streamoff_calls_ = 0;
  std::map<uint32_t, int32_t> controls_;
  std::map<uint8_t, uint32_t> xu_writes_;
};

}  // namespace longmap::drivers::v4l2::testing
