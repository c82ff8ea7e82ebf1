#pragma once

// A whole file mapped read-only into memory, for loading large localization maps in place: the
// kernel pages the file in (prefaulted with MAP_POPULATE, so queries do not take page faults) and
// the arrays are used where they lie instead of being copied into vectors.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "shared/core/status.h"

namespace longmap::loc {

class MappedFile {
 public:
  // The mapping is shared: arrays that view it hold the shared_ptr (PodArray's keeper).
  static core::Expected<std::shared_ptr<const MappedFile>> Open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  MappedFile(std::string path, const uint8_t* data, size_t size)
      : path_(std::move(path)), data_(data), size_(size) {}

  std::string path_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace longmap::loc
