#pragma once

// A whole file mapped read-only into memory, so that a reader uses its bytes where they lie: the
// localization map's index arrays are used in place, and a map file is decoded chunk by chunk
// without a copy into a read buffer.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "shared/core/status.h"

namespace longmap::core {

class MappedFile {
 public:
  enum class Access {
    // Prefaulted (MAP_POPULATE) so that later random reads take no page fault: for data used in
    // place by queries.
    kRandom,
    // Paged in as read, with read-ahead; Release() drops what was read, so a reader that streams
    // through the file keeps about one chunk resident.
    kSequential,
  };

  // The mapping is shared: arrays that view it hold the shared_ptr (loc::PodArray's keeper). A
  // missing file is kNotFound ("map.lmap: cannot open <what>: No such file or directory"); an
  // empty one maps to data() == nullptr, size() == 0.
  static Expected<std::shared_ptr<const MappedFile>> Open(const std::string& path,
                                                          Access access = Access::kRandom,
                                                          const std::string& what = "");
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& path() const { return path_; }

  // Pages in [offset, offset + bytes) before they are read (one request instead of a fault per
  // page); a hint, a kernel without MADV_POPULATE_READ just faults them in.
  void Prefetch(size_t offset, size_t bytes) const;
  // Gives back the whole pages inside [offset, offset + bytes): a later read faults them in
  // again from the page cache, so the bytes stay valid.
  void Release(size_t offset, size_t bytes) const;

 private:
  MappedFile(std::string path, const uint8_t* data, size_t size)
      : path_(std::move(path)), data_(data), size_(size) {}

  std::string path_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace longmap::core
