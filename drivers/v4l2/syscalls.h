#pragma once

// The seam between the V4L2 capture code and the kernel: every system call the camera makes goes
// through this interface, with POSIX conventions unchanged (return -1 and set errno), so a test
// can stand in a fake device that produces frames, EINTR, EAGAIN, corrupt buffers and unplugs.

#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace longmap::drivers::v4l2 {

class V4l2Syscalls {
 public:
  virtual ~V4l2Syscalls() = default;
  virtual int Open(const char* path, int flags) = 0;
  virtual int Close(int fd) = 0;
  virtual int Ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* Mmap(size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int Munmap(void* address, size_t length) = 0;
  virtual int Poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
};

// The real thing: open(2), close(2), ioctl(2), mmap(2), munmap(2), poll(2).
class LinuxV4l2Syscalls final : public V4l2Syscalls {
 public:
  int Open(const char* path, int flags) override;
  int Close(int fd) override;
  int Ioctl(int fd, unsigned long request, void* arg) override;
  void* Mmap(size_t length, int prot, int flags, int fd, off_t offset) override;
  int Munmap(void* address, size_t length) override;
  int Poll(pollfd* fds, nfds_t count, int timeout_ms) override;
};

}  // namespace longmap::drivers::v4l2
