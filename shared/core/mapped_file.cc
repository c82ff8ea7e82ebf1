#include "shared/core/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace longmap::core {
namespace {

size_t PageBytes() {
  static const size_t bytes = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  return bytes;
}

#ifndef MADV_POPULATE_READ
constexpr int MADV_POPULATE_READ = 22;  // Linux 5.14; older kernels answer EINVAL
#endif

}  // namespace

Expected<std::shared_ptr<const MappedFile>> MappedFile::Open(const std::string& path, Access access,
                                                             const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    const std::string message =
        path + ": cannot open" + (what.empty() ? "" : " " + what) + ": " + std::strerror(error);
    return error == ENOENT ? NotFound(message) : IoError(message);
  }
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    return IoError(path + ": cannot stat: " + std::strerror(error));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return IoError(path + ": not a regular file");
  }
  const size_t size = static_cast<size_t>(st.st_size);
  const uint8_t* data = nullptr;
  if (size > 0) {
    const int flags = MAP_PRIVATE | (access == Access::kRandom ? MAP_POPULATE : 0);
    void* mapped = ::mmap(nullptr, size, PROT_READ, flags, fd, 0);
    if (mapped == MAP_FAILED) {
      const int error = errno;
      ::close(fd);
      return IoError(path + ": cannot map " + std::to_string(size) + " bytes: " + std::strerror(error));
    }
    if (access == Access::kSequential) ::madvise(mapped, size, MADV_SEQUENTIAL);
    data = static_cast<const uint8_t*>(mapped);
  }
  ::close(fd);  // the mapping keeps the file open
  return std::shared_ptr<const MappedFile>(new MappedFile(path, data, size));
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<uint8_t*>(data_), size_);
}

void MappedFile::Prefetch(size_t offset, size_t bytes) const {
  if (data_ == nullptr || offset >= size_) return;
  bytes = std::min(bytes, size_ - offset);
  const size_t begin = offset / PageBytes() * PageBytes();
  ::madvise(const_cast<uint8_t*>(data_) + begin, offset + bytes - begin, MADV_POPULATE_READ);
}

void MappedFile::Release(size_t offset, size_t bytes) const {
  if (data_ == nullptr || offset >= size_) return;
  bytes = std::min(bytes, size_ - offset);
  const size_t page = PageBytes();
  const size_t begin = (offset + page - 1) / page * page;
  const size_t end = (offset + bytes) / page * page;
  if (end > begin) ::madvise(const_cast<uint8_t*>(data_) + begin, end - begin, MADV_DONTNEED);
}

}  // namespace longmap::core
