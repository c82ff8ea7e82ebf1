#pragma once

// The small binary container shared by the projection and index files:
//
//   magic      8 bytes, names the content ("LMPROJ\0\0", "LMIMI\0\0\0")
//   version    uint32
//   fields     little-endian scalars and arrays, written and read in the same order
//   checksum   uint64, over every byte before it
//
// The checksum (64-bit FNV-1a over 8-byte words, then over the tail bytes) catches bit rot and
// files cut short; the reader also checks that each array fits in what is left of the file before
// allocating, so a corrupt length fails cleanly instead of asking for terabytes. Every error names
// the file and the field. Writes go through core::AtomicFileWriter, so a crash mid-save leaves the
// old file.

#include <bit>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/status.h"

namespace longmap::loc {

static_assert(std::endian::native == std::endian::little,
              "binary map files are little-endian; add byte swapping for this target");

// Running checksum; Update() may be called on any split of the bytes only if writer and reader
// split them the same way, which they do (field by field).
class Checksum {
 public:
  void Update(const void* data, size_t size);
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

class BinaryWriter {
 public:
  static core::Expected<BinaryWriter> Open(const std::string& path, const char (&magic)[9],
                                           uint32_t version);

  template <typename T>
  core::Status Scalar(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    return Bytes(&value, sizeof(T));
  }
  // Writes the element count (uint64) and the elements.
  template <typename T>
  core::Status Array(std::span<const T> values) {
    static_assert(std::is_trivially_copyable_v<T>);
    LONGMAP_RETURN_IF_ERROR(Scalar<uint64_t>(values.size()));
    return Bytes(values.data(), values.size() * sizeof(T));
  }
  template <typename T>
  core::Status Array(const std::vector<T>& values) {
    return Array(std::span<const T>(values));
  }
  core::Status Bytes(const void* data, size_t size);
  // Appends the checksum and renames the file into place.
  core::Status Commit();

 private:
  explicit BinaryWriter(core::AtomicFileWriter writer) : writer_(std::move(writer)) {}
  core::AtomicFileWriter writer_;
  Checksum checksum_;
};

class BinaryReader {
 public:
  // Opens `path`, checks the magic and returns the reader positioned after the version, which
  // is returned through *version for the caller to accept or reject.
  static core::Expected<BinaryReader> Open(const std::string& path, const char (&magic)[9],
                                           uint32_t* version);

  template <typename T>
  core::Status Scalar(const char* field, T* value) {
    static_assert(std::is_trivially_copyable_v<T>);
    return Bytes(field, value, sizeof(T));
  }
  // Reads a count and that many elements; the count must equal `expected_count` unless that is
  // kAnyCount, and must fit in the rest of the file.
  static constexpr uint64_t kAnyCount = ~0ull;
  template <typename T>
  core::Status Array(const char* field, std::vector<T>* values, uint64_t expected_count = kAnyCount) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint64_t count = 0;
    LONGMAP_RETURN_IF_ERROR(Scalar(field, &count));
    if (expected_count != kAnyCount && count != expected_count) {
      return Error(field, "expected " + std::to_string(expected_count) + " elements, got " +
                              std::to_string(count));
    }
    if (count > Remaining() / sizeof(T)) {
      return Error(field, std::to_string(count) + " elements of " + std::to_string(sizeof(T)) +
                              " bytes do not fit in the " + std::to_string(Remaining()) +
                              " bytes left (truncated or corrupt file)");
    }
    values->resize(count);
    return Bytes(field, values->data(), count * sizeof(T));
  }
  core::Status Bytes(const char* field, void* data, size_t size);
  // Reads the stored checksum, compares it, and checks that nothing follows it.
  core::Status Finish();

  // "file: field 'name': message" as a kCorrupt status, for the caller's semantic checks too.
  core::Status Error(const char* field, const std::string& message) const;
  const std::string& path() const { return path_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  BinaryReader(std::string path, std::FILE* file, uint64_t size)
      : path_(std::move(path)), file_(file), size_(size) {}
  uint64_t Remaining() const { return size_ - position_; }

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  uint64_t size_ = 0;
  uint64_t position_ = 0;
  Checksum checksum_;
};

}  // namespace longmap::loc
