#include "tests/unit/drivers/fake_v4l2.h"

#include <linux/uvcvideo.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "drivers/v4l2/pixel_format.h"

namespace longmap::drivers::v4l2::testing {
namespace {
constexpr off_t kOffsetStride = 1 << 20;  // buffer i is mmapped at offset i * 1 MiB
}

FakeV4l2::Device* FakeV4l2::DeviceOf(int fd) {
  auto it = fds_.find(fd);
  if (it == fds_.end()) return nullptr;
  auto node = nodes_.find(it->second);
  return node == nodes_.end() ? nullptr : &node->second;
}

double FakeV4l2::fps(const std::string& path) const {
  const Device& d = nodes_.at(path);
  return static_cast<double>(d.timeperframe.denominator) / d.timeperframe.numerator;
}

int FakeV4l2::Open(const char* path, int /*flags*/) {
  auto it = nodes_.find(path);
  if (it == nodes_.end() || it->second.unplugged) {
    errno = ENOENT;
    return -1;
  }
  const int fd = next_fd_++;
  fds_[fd] = path;
  return fd;
}

int FakeV4l2::Close(int fd) {
  if (fds_.erase(fd) == 0) {
    errno = EBADF;
    return -1;
  }
  return 0;
}

void FakeV4l2::Fill(Device& d, Buffer& b, const FakeEvent& e) {
  const int bpp = BytesPerPixel(d.fourcc);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const uint8_t grey = static_cast<uint8_t>(e.fill + x + y);
      uint8_t* p = b.data.data() + static_cast<size_t>(y) * d.bytes_per_line + x * bpp;
      if (d.fourcc == kFourCcY16) {
        p[0] = 0x5a;  // low byte: must be discarded
        p[1] = grey;
      } else if (d.fourcc == kFourCcYuyv) {
        p[0] = grey;
        p[1] = 0x80;  // chroma: must be discarded
      } else {
        p[0] = grey;
      }
    }
  }
  v4l2_buffer& out = b.done;
  out.bytesused = e.bytesused >= 0 ? static_cast<uint32_t>(e.bytesused) : d.size_image;
  out.sequence = e.sequence;
  out.timestamp.tv_sec = e.t_ns / 1'000'000'000;
  out.timestamp.tv_usec = (e.t_ns % 1'000'000'000) / 1000;
  out.flags = (e.monotonic ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
              V4L2_BUF_FLAG_TSTAMP_SRC_SOE | V4L2_BUF_FLAG_DONE;
  if (e.error_flag) out.flags |= V4L2_BUF_FLAG_ERROR;
}

int FakeV4l2::Ioctl(int fd, unsigned long request, void* arg) {
  Device* d = DeviceOf(fd);
  if (d == nullptr) {
    errno = EBADF;
    return -1;
  }
  if (request == VIDIOC_DQBUF) {
    if (d->dqbuf_eintr) {
      d->dqbuf_eintr = false;
      errno = EINTR;
      return -1;
    }
    if (d->done.empty()) {
      errno = d->unplugged ? EIO : EAGAIN;
      return -1;
    }
    const uint32_t index = d->done.front();
    d->done.pop_front();
    auto* buf = static_cast<v4l2_buffer*>(arg);
    *buf = d->buffers[index].done;
    buf->index = index;
    buf->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf->memory = V4L2_MEMORY_MMAP;
    return 0;
  }
  if (d->unplugged) {
    if (request == VIDIOC_STREAMOFF) ++streamoff_calls_;
    errno = ENODEV;
    return -1;
  }
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof(*cap));
      std::strcpy(reinterpret_cast<char*>(cap->driver), "uvcvideo");
      std::strcpy(reinterpret_cast<char*>(cap->card), "fake camera");
      cap->device_caps = d->node.device_caps;
      cap->capabilities = d->node.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* desc = static_cast<v4l2_fmtdesc*>(arg);
      if (desc->index >= d->node.formats.size()) {
        errno = EINVAL;
        return -1;
      }
      desc->pixelformat = d->node.formats[desc->index];
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* size = static_cast<v4l2_frmsizeenum*>(arg);
      if (size->index > 0) {
        errno = EINVAL;
        return -1;
      }
      size->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      size->discrete.width = d->node.native_width;
      size->discrete.height = d->node.native_height;
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      bool offered = false;
      for (uint32_t f : d->node.formats) offered |= f == fmt->fmt.pix.pixelformat;
      if (!offered) fmt->fmt.pix.pixelformat = d->node.formats.front();
      fmt->fmt.pix.width = d->node.native_width;
      fmt->fmt.pix.height = d->node.native_height;
      d->fourcc = fmt->fmt.pix.pixelformat;
      d->width = d->node.native_width;
      d->height = d->node.native_height;
      d->bytes_per_line = d->width * BytesPerPixel(d->fourcc) + d->node.stride_padding;
      d->size_image = d->bytes_per_line * d->height;
      fmt->fmt.pix.bytesperline = d->bytes_per_line;
      fmt->fmt.pix.sizeimage = d->size_image;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* parm = static_cast<v4l2_streamparm*>(arg);
      if (request == VIDIOC_S_PARM) d->timeperframe = parm->parm.capture.timeperframe;
      parm->parm.capture.capability = d->node.can_set_rate ? V4L2_CAP_TIMEPERFRAME : 0;
      parm->parm.capture.timeperframe = d->timeperframe;
      return 0;
    }
    case VIDIOC_S_CTRL: {
      auto* ctrl = static_cast<v4l2_control*>(arg);
      controls_[ctrl->id] = ctrl->value;
      return 0;
    }
    case UVCIOC_CTRL_QUERY: {
      auto* q = static_cast<uvc_xu_control_query*>(arg);
      xu_writes_[q->selector] = q->size == 1 ? q->data[0] : (q->data[0] | (q->data[1] << 8));
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* req = static_cast<v4l2_requestbuffers*>(arg);
      d->buffers.clear();
      d->queued.clear();
      d->done.clear();
      if (req->count > 8) req->count = 8;
      for (uint32_t i = 0; i < req->count; ++i) {
        Buffer b;
        b.data.assign(d->size_image, 0);
        d->buffers.push_back(std::move(b));
      }
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->index >= d->buffers.size()) {
        errno = EINVAL;
        return -1;
      }
      buf->length = d->size_image;
      buf->m.offset = buf->index * kOffsetStride;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->index >= d->buffers.size() || d->buffers[buf->index].queued) {
        errno = EINVAL;
        return -1;
      }
      d->buffers[buf->index].queued = true;
      d->queued.push_back(buf->index);
      return 0;
    }
    case VIDIOC_STREAMON:
      d->streaming = true;
      return 0;
    case VIDIOC_STREAMOFF:
      ++streamoff_calls_;
      d->streaming = false;
      for (Buffer& b : d->buffers) b.queued = false;
      d->queued.clear();
      d->done.clear();
      return 0;
    default:
      errno = ENOTTY;
      return -1;
  }
}

void* FakeV4l2::Mmap(size_t length, int /*prot*/, int /*flags*/, int fd, off_t offset) {
  Device* d = DeviceOf(fd);
  const size_t index = static_cast<size_t>(offset / kOffsetStride);
  if (d == nullptr || index >= d->buffers.size() || length != d->buffers[index].data.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  ++mapped_;
  return d->buffers[index].data.data();
}

int FakeV4l2::Munmap(void* /*address*/, size_t /*length*/) {
  --mapped_;
  return 0;
}

int FakeV4l2::Poll(pollfd* fds, nfds_t /*count*/, int /*timeout_ms*/) {
  Device* d = DeviceOf(fds[0].fd);
  fds[0].revents = 0;
  if (d == nullptr) {
    fds[0].revents = POLLNVAL;
    return 1;
  }
  for (;;) {
    if (d->unplugged) {
      fds[0].revents = POLLERR;
      return 1;
    }
    if (!d->done.empty()) {
      fds[0].revents = POLLIN;
      return 1;
    }
    if (d->node.script.empty()) return 0;  // timeout
    const FakeEvent e = d->node.script.front();
    d->node.script.pop_front();
    switch (e.kind) {
      case FakeEvent::Kind::kPollEintr:
        errno = EINTR;
        return -1;
      case FakeEvent::Kind::kDqbufEintr:
        d->dqbuf_eintr = true;
        continue;  // the next event happens in this same poll
      case FakeEvent::Kind::kSpuriousWake:
        fds[0].revents = POLLIN;
        return 1;
      case FakeEvent::Kind::kUnplug:
        // uvc_queue_cancel(queue, 1): every queued buffer completes in error.
        for (uint32_t index : d->queued) {
          Buffer& b = d->buffers[index];
          b.queued = false;
          b.done = v4l2_buffer{};
          b.done.flags = V4L2_BUF_FLAG_ERROR | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
          d->done.push_back(index);
        }
        d->queued.clear();
        d->unplugged = true;
        continue;
      case FakeEvent::Kind::kFrame:
        if (!d->streaming || d->queued.empty()) continue;  // no buffer: the driver drops it
        const uint32_t index = d->queued.front();
        d->queued.pop_front();
        d->buffers[index].queued = false;
        Fill(*d, d->buffers[index], e);
        d->done.push_back(index);
        continue;
    }
  }
}

}  // namespace longmap::drivers::v4l2::testing
