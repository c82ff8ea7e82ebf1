#include "shared/core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <unordered_set>

namespace longmap::core {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

std::string ParentDirectory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

constexpr std::string_view kTempInfix = ".tmp.";

// The pid in "<name>.tmp.<pid>.<n>", or 0.
pid_t WriterPid(std::string_view suffix) {
  pid_t pid = 0;
  size_t i = 0;
  for (; i < suffix.size() && suffix[i] >= '0' && suffix[i] <= '9' && pid < 100000000; ++i) {
    pid = pid * 10 + (suffix[i] - '0');
  }
  return i > 0 && i < suffix.size() && suffix[i] == '.' ? pid : 0;
}

// The temporaries this process has open (between Open and Commit/Abandon): a dead predecessor
// with our pid (a restarted daemon in a container) left the others.
std::mutex live_temps_mutex;
std::unordered_set<std::string>& LiveTemps() {
  static std::unordered_set<std::string>* temps = new std::unordered_set<std::string>();
  return *temps;
}
bool IsLiveTemp(const std::string& temp_path) {
  std::lock_guard<std::mutex> lock(live_temps_mutex);
  return LiveTemps().count(temp_path) > 0;
}
void SetLiveTemp(const std::string& temp_path, bool live) {
  std::lock_guard<std::mutex> lock(live_temps_mutex);
  if (live) {
    LiveTemps().insert(temp_path);
  } else {
    LiveTemps().erase(temp_path);
  }
}

}  // namespace

Expected<AtomicFileWriter> AtomicFileWriter::Open(const std::string& path) {
  static std::atomic<int> counter{0};
  // A failure to remove a dead writer's leftovers must not stop this write.
  (void)RemoveStaleTemporaries(path);
  const std::string temp_path = path + std::string(kTempInfix) + std::to_string(getpid()) + "." +
                                std::to_string(counter++);
  SetLiveTemp(temp_path, true);
  const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    SetLiveTemp(temp_path, false);
    return IoError(path + ": cannot create temporary file " + temp_path + ": " + ErrnoText());
  }
  if (::flock(fd, LOCK_EX) != 0) {
    const std::string message = path + ": cannot lock temporary file " + temp_path + ": " + ErrnoText();
    ::close(fd);
    ::unlink(temp_path.c_str());
    SetLiveTemp(temp_path, false);
    return IoError(message);
  }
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
  if (!temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
    SetLiveTemp(temp_path_, false);
  }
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
  SetLiveTemp(temp_path_, false);
  committed_ = true;
  return FsyncDirectory(ParentDirectory(path_));
}

// A writer holds an exclusive flock on its temporary file from creation to commit, and the kernel
// drops it when the writer dies. A temporary file is a dead writer's when its lock can be taken
// and its writer is gone: the pid in its name is no process (the pid covers the moment between a
// live writer's create and its flock; the lock covers writers in another pid namespace), or it is
// this process's pid but not one of this process's open temporaries.
Expected<int> RemoveStaleTemporaries(const std::string& path) {
  const std::filesystem::path target(path);
  const std::string prefix = target.filename().string() + std::string(kTempInfix);
  std::error_code error;
  std::filesystem::directory_iterator it(ParentDirectory(path), error);
  if (error) return 0;
  int removed = 0;
  for (; !error && it != std::filesystem::directory_iterator(); it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const pid_t pid = WriterPid(std::string_view(name).substr(prefix.size()));
    if (pid <= 0) continue;
    const std::string temp_path = it->path().string();
    if (pid == getpid() && IsLiveTemp(temp_path)) continue;
    const int fd = ::open(temp_path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    const bool unlocked = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    const bool gone = pid == getpid() || (::kill(pid, 0) != 0 && errno == ESRCH);
    const bool stale = unlocked && gone;
    const bool unlinked = stale && ::unlink(temp_path.c_str()) == 0;
    const std::string unlink_error = stale && !unlinked ? ErrnoText() : "";
    ::close(fd);
    if (stale && !unlinked) {
      return IoError(temp_path + ": cannot remove a dead writer's temporary file: " + unlink_error);
    }
    removed += unlinked;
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
