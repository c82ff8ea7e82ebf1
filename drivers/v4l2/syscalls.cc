#include "drivers/v4l2/syscalls.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace longmap::drivers::v4l2 {

int LinuxV4l2Syscalls::Open(const char* path, int flags) { return ::open(path, flags | O_CLOEXEC); }
int LinuxV4l2Syscalls::Close(int fd) { return ::close(fd); }
int LinuxV4l2Syscalls::Ioctl(int fd, unsigned long request, void* arg) {
  return ::ioctl(fd, request, arg);
}
void* LinuxV4l2Syscalls::Mmap(size_t length, int prot, int flags, int fd, off_t offset) {
  return ::mmap(nullptr, length, prot, flags, fd, offset);
}
int LinuxV4l2Syscalls::Munmap(void* address, size_t length) { return ::munmap(address, length); }
int LinuxV4l2Syscalls::Poll(pollfd* fds, nfds_t count, int timeout_ms) {
  return ::poll(fds, count, timeout_ms);
}

}  // namespace longmap::drivers::v4l2
