#include "shared/core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace longmap::core {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

std::string ParentDirectory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

Expected<AtomicFileWriter> AtomicFileWriter::Open(const std::string& path) {
  static std::atomic<int> counter{0};
  const std::string temp_path =
      path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return IoError(path + ": cannot create temporary file " + temp_path + ": " + ErrnoText());
  return AtomicFileWriter(path, temp_path, fd);
}

AtomicFileWriter::AtomicFileWriter(AtomicFileWriter&& other) noexcept
    : path_(std::move(other.path_)), temp_path_(std::move(other.temp_path_)), fd_(other.fd_),
      committed_(other.committed_) {
  other.fd_ = -1;
  other.committed_ = true;  // the moved-from object owns nothing to clean up
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) Abandon();
}

void AtomicFileWriter::Abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
}

Status AtomicFileWriter::Write(const void* data, size_t size) {
  if (fd_ < 0) return FailedPrecondition(path_ + ": write after commit or failure");
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return IoError(path_ + ": write to " + temp_path_ + " failed: " + ErrnoText());
    }
    p += n;
    size -= static_cast<size_t>(n);
  }
  return Status::Ok();
}

Status AtomicFileWriter::Commit() {
  if (fd_ < 0) return FailedPrecondition(path_ + ": commit after commit or failure");
  if (::fsync(fd_) != 0) return IoError(path_ + ": fsync of " + temp_path_ + " failed: " + ErrnoText());
  if (::close(fd_) != 0) {
    fd_ = -1;
    return IoError(path_ + ": close of " + temp_path_ + " failed: " + ErrnoText());
  }
  fd_ = -1;
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    return IoError(path_ + ": rename from " + temp_path_ + " failed: " + ErrnoText());
  }
  committed_ = true;
  return FsyncDirectory(ParentDirectory(path_));
}

Expected<int> RemoveStaleTemporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string prefix = fs::path(path).filename().string() + ".tmp.";
  std::error_code error;
  fs::directory_iterator it(ParentDirectory(path), error);
  if (error) return 0;
  int removed = 0;
  for (; it != fs::directory_iterator(); it.increment(error)) {
    if (error) break;
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // "<pid>.<n>" after the prefix; anything else is not ours.
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size() ||
        rest.find_first_not_of("0123456789.") != std::string::npos ||
        rest.find('.', dot + 1) != std::string::npos || dot > 9) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, dot)));
    if (pid <= 0) continue;
    const bool alive = pid != getpid() && (::kill(pid, 0) == 0 || errno == EPERM);
    if (alive) continue;
    if (fs::remove(it->path(), error)) ++removed;
    if (error) {
      return IoError(it->path().string() + ": cannot remove a stale temporary file: " +
                     error.message());
    }
  }
  return removed;
}

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  LONGMAP_ASSIGN_OR_RETURN(AtomicFileWriter writer, AtomicFileWriter::Open(path));
  LONGMAP_RETURN_IF_ERROR(writer.Write(contents));
  return writer.Commit();
}

Status FsyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return IoError(dir + ": cannot open directory to fsync: " + ErrnoText());
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return IoError(dir + ": fsync of directory failed: " + ErrnoText());
  return Status::Ok();
}

Expected<std::string> ReadFileToString(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(path + ": read failed");
  return ss.str();
}

}  // namespace longmap::core
