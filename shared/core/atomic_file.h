#pragma once

// Files are written so that a crash at any moment leaves the old file or the new one, never a mix:
// write to a temporary file in the same directory, fsync it, rename it over the target, fsync the
// directory (rename is atomic within a file system; the directory fsync makes it durable). A
// writer killed mid-write leaves its temporary file; the next writer of the same path removes it.

#include <cstddef>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace longmap::core {

class AtomicFileWriter {
 public:
  // Creates "<path>.tmp.<pid>.<n>" beside `path`, after removing the ones of writers of `path`
  // that died (RemoveStaleTemporaries).
  static Expected<AtomicFileWriter> Open(const std::string& path);
  AtomicFileWriter(AtomicFileWriter&& other) noexcept;
  AtomicFileWriter& operator=(AtomicFileWriter&&) = delete;
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  // Removes the temporary file unless Commit() succeeded: an abandoned write changes nothing.
  ~AtomicFileWriter();

  Status Write(const void* data, size_t size);
  Status Write(std::string_view bytes) { return Write(bytes.data(), bytes.size()); }
  // fsync, rename over the target, fsync the directory.
  Status Commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_path_; }

 private:
  AtomicFileWriter(std::string path, std::string temp_path, int fd)
      : path_(std::move(path)), temp_path_(std::move(temp_path)), fd_(fd) {}
  void Abandon();

  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
  bool committed_ = false;
};

// Removes the "<path>.tmp.<pid>.<n>" files that writers of `path` left behind when their process
// died between Open and Commit (a crash, SIGKILL, power loss): a temporary whose flock is free and
// whose pid is no process, or is this process's pid but none of its open writers (a restarted
// daemon, in a container, may get the pid of the one that died). Open calls it; a caller may call
// it earlier (at start, for a file it writes only at exit). Returns how many files it removed; a
// missing folder is 0.
Expected<int> RemoveStaleTemporaries(const std::string& path);
// The whole of `contents` into `path`, atomically.
Status WriteFileAtomically(const std::string& path, std::string_view contents);
// Makes a rename or a creation inside `dir` durable.
Status FsyncDirectory(const std::string& dir);
// The whole file, or an error naming it.
Expected<std::string> ReadFileToString(const std::string& path);

}  // namespace longmap::core
