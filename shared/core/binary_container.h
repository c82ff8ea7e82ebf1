#pragma once

// The one binary file container of longmap. Map files (shared/map/storage.h), localization maps,
// descriptor projections and multi-indices (shared/loc) are each a format of it: a magic that
// names the content and a version of its own.
//
//   header  magic[8] | u32 version | u32 crc32(magic, version)                                16 B
//   chunk   zero padding, so that the payload starts at a multiple of 64 from the file's start |
//           name[16] (ASCII, NUL-padded) | u64 payload bytes | u32 0 | u32 crc32 |            32 B
//           payload
//   end     a last chunk named "end", payload the u64 number of chunks before it; nothing after.
// Integers little-endian. A chunk's CRC-32 (zlib) covers the first 28 bytes of its header (name,
// size) and its payload, so a damaged chunk is named by the error.
//
// Why a hand-written container rather than a serialization library from Debian: protobuf (what
// maplab uses) caps a message at 2 GiB, so a paper-scale map must be split by hand anyway, and it
// parses repeated fields element by element; here keypoint, descriptor and index arrays are
// written and read as blocks, the localization map's arrays are used where they lie in the
// mapping, and a per-chunk CRC names the damaged chunk. CRC-32 (zlib, already pulled in by
// OpenCV) detects every burst error up to 32 bits and other corruption with probability
// 1 - 2^-32, at GB/s.
//
// Reading: ContainerReader::Open maps the file (core::MappedFile) and walks the chunk headers
// before anything else. Every size is checked against the file before a byte it covers is
// trusted; a file cut anywhere, also at a chunk boundary (no end chunk, or one that counts other
// chunks than there are), is "truncated"; non-zero padding or a name that is not text is
// "corrupt". Payloads are spans into the mapping, 64-byte aligned, so arrays of any scalar type
// or of 64-byte descriptors are used in place (one cache line per descriptor), and Payload()
// checks a chunk's CRC before handing it out. Every error names the file and the chunk (name and
// offset), and the field when a field is wrong: a count read from a payload is bounded by the
// bytes left (PayloadReader::GetCount) before anything is allocated for it.
//
// Writing: ContainerWriter writes through core::AtomicFileWriter (temp + fsync + rename; the
// temporary files of writers that died are removed when the next write of that file starts).

#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/mapped_file.h"
#include "shared/core/status.h"

namespace longmap::core {

// One use of the container.
struct ContainerFormat {
  const char* description;  // what the file holds, for errors: "not a map file (wrong magic)"
  char magic[9];            // 8 bytes (the 9th is the literal's NUL)
  uint32_t version;         // the one version this build writes and reads
};

constexpr size_t kContainerAlignment = 64;  // of every payload, from the start of the file
constexpr size_t kChunkNameBytes = 16;      // names are 1..15 printable ASCII characters

template <typename T>
std::span<const uint8_t> AsBytes(std::span<const T> values) {
  static_assert(std::is_trivially_copyable_v<T>);
  return {reinterpret_cast<const uint8_t*>(values.data()), values.size_bytes()};
}
template <typename T>
std::span<const uint8_t> AsBytes(const std::vector<T>& values) {
  return AsBytes(std::span<const T>(values));
}

// Fields of a payload, appended in order.
class PayloadWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    PutBytes(&value, sizeof(T));
  }
  void PutBytes(const void* data, size_t size) { buffer_.append(static_cast<const char*>(data), size); }
  // u32 length | bytes.
  void PutString(std::string_view s) {
    Put(static_cast<uint32_t>(s.size()));
    PutBytes(s.data(), s.size());
  }
  std::string& buffer() { return buffer_; }
  std::span<const uint8_t> bytes() const {
    return {reinterpret_cast<const uint8_t*>(buffer_.data()), buffer_.size()};
  }

 private:
  std::string buffer_;
};

// Fields of a payload, read in order; every read is bounds-checked and an error names the file,
// the chunk and the field (as kCorrupt).
class PayloadReader {
 public:
  // `where` prefixes the errors: "map.lmap: chunk 'vertices' at offset 4160" (none if empty, for a
  // caller that adds its own context).
  PayloadReader(std::span<const uint8_t> data, std::string where)
      : data_(data), where_(std::move(where)) {}

  Status Read(void* out, size_t size, const char* field);
  template <typename T>
  Status Get(T* out, const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    return Read(out, sizeof(T), field);
  }
  // A u64 count of items of at least `min_item_bytes` each, rejected unless the rest of the
  // payload can hold that many: what a caller then allocates is bounded by the file's size.
  Status GetCount(uint64_t* count, size_t min_item_bytes, const char* field);
  // u32 length | bytes, the length bounded by the bytes left.
  Status GetString(std::string* s, const char* field);
  // A u8 that must be 0 or 1.
  Status GetFlag(bool* flag, const char* field);
  // The next `size` bytes in place.
  Status Take(size_t size, const char* field, const uint8_t** out);

  size_t remaining() const { return data_.size() - position_; }
  bool AtEnd() const { return position_ == data_.size(); }
  // Ok when every byte was read, else "N trailing bytes".
  Status Finish() const;
  // "where: field 'name': message" as kCorrupt, for the caller's own checks of a value.
  Status Error(const char* field, const std::string& message) const;
  const std::string& where() const { return where_; }

 private:
  std::string Prefix() const { return where_.empty() ? std::string() : where_ + ": "; }

  std::span<const uint8_t> data_;
  size_t position_ = 0;
  std::string where_;
};

class ContainerWriter {
 public:
  static Expected<ContainerWriter> Open(const std::string& path, const ContainerFormat& format);

  // `name`: 1..15 printable ASCII characters, not "end" (a programming error otherwise).
  Status WriteChunk(std::string_view name, std::span<const uint8_t> payload);
  template <typename T>
  Status WriteArray(std::string_view name, std::span<const T> values) {
    return WriteChunk(name, AsBytes(values));
  }
  template <typename T>
  Status WriteArray(std::string_view name, const std::vector<T>& values) {
    return WriteChunk(name, AsBytes(values));
  }
  // Writes the end chunk and renames the file into place.
  Status Commit();

  const std::string& path() const { return file_.path(); }

 private:
  explicit ContainerWriter(AtomicFileWriter file) : file_(std::move(file)) {}
  Status WriteChunkUnchecked(std::string_view name, std::span<const uint8_t> payload);

  AtomicFileWriter file_;
  uint64_t offset_ = 0;
  uint64_t num_chunks_ = 0;
};

struct ChunkInfo {
  std::string name;
  uint64_t header_offset = 0;   // where its 32-byte header starts
  uint64_t payload_offset = 0;  // a multiple of kContainerAlignment
  uint64_t payload_bytes = 0;
  uint32_t crc = 0;             // as stored
};

class ContainerReader {
 public:
  // Maps `path`, checks the header against `format` (magic, then the header's CRC, then the
  // version) and walks every chunk header. kNotFound for a missing file, kParseError for another
  // kind of file, kUnsupported for another version, kCorrupt for a damaged or truncated one.
  // kSequential suits a reader that decodes the chunks in order and releases each after it.
  static Expected<ContainerReader> Open(const std::string& path, const ContainerFormat& format,
                                        MappedFile::Access access = MappedFile::Access::kRandom);

  const std::string& path() const { return file_->path(); }
  // The chunks in file order, without the end chunk.
  size_t num_chunks() const { return chunks_.size(); }
  const ChunkInfo& chunk(size_t i) const { return chunks_[i]; }
  // "path: chunk 'name' at offset N", the prefix of every error about chunk i.
  std::string Where(size_t i) const;

  // Chunk i's payload, after its CRC is checked.
  Expected<std::span<const uint8_t>> Payload(size_t i) const;
  // A PayloadReader over chunk i's checked payload.
  Expected<PayloadReader> Fields(size_t i) const;
  // Every chunk's CRC, for a format that uses its chunks in place.
  Status VerifyAll() const;
  // The one chunk named `name` (an error if there is none, or more than one).
  Expected<size_t> Find(std::string_view name) const;
  // Chunk `name` as exactly `count` elements of T, in place (its CRC checked).
  template <typename T>
  Expected<std::span<const T>> Array(std::string_view name, uint64_t count) const {
    static_assert(std::is_trivially_copyable_v<T> && alignof(T) <= kContainerAlignment);
    LONGMAP_ASSIGN_OR_RETURN(const size_t i, Find(name));
    const uint64_t bytes = chunks_[i].payload_bytes;
    if (bytes % sizeof(T) != 0 || bytes / sizeof(T) != count) {
      return Corrupt(Where(i) + ": " + std::to_string(bytes) + " bytes, expected " +
                     std::to_string(count) + " elements of " + std::to_string(sizeof(T)) + " bytes");
    }
    LONGMAP_ASSIGN_OR_RETURN(const std::span<const uint8_t> payload, Payload(i));
    return std::span<const T>(reinterpret_cast<const T*>(payload.data()), count);
  }
  // Gives back the memory of chunk i's pages once it has been decoded (kSequential readers).
  void Release(size_t i) const;

  // Keeps the mapping alive for arrays that view it.
  const std::shared_ptr<const MappedFile>& file() const { return file_; }

 private:
  ContainerReader(std::shared_ptr<const MappedFile> file, std::vector<ChunkInfo> chunks)
      : file_(std::move(file)), chunks_(std::move(chunks)) {}

  std::shared_ptr<const MappedFile> file_;
  std::vector<ChunkInfo> chunks_;
};

}  // namespace longmap::core
