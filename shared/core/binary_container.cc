#include "shared/core/binary_container.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>

namespace longmap::core {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the container is little-endian and is read and written by memcpy");

constexpr size_t kHeaderBytes = 16;
constexpr size_t kChunkHeaderBytes = 32;
constexpr size_t kChunkCrcOffset = 28;  // the CRC covers the header bytes before it
constexpr std::string_view kEndName = "end";

uint32_t Crc(uint32_t crc, const void* data, size_t size) {
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {  // zlib takes uInt lengths
    const uInt n = static_cast<uInt>(std::min<size_t>(size, size_t{1} << 30));
    crc = static_cast<uint32_t>(crc32(crc, p, n));
    p += n;
    size -= n;
  }
  return crc;
}

// Where the header of a chunk starts, if the previous one ended at `end`: its payload lands on
// the alignment.
uint64_t NextChunkHeader(uint64_t end) {
  const uint64_t payload = (end + kChunkHeaderBytes + kContainerAlignment - 1) / kContainerAlignment *
                           kContainerAlignment;
  return payload - kChunkHeaderBytes;
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() >= kChunkNameBytes) return false;
  return std::all_of(name.begin(), name.end(), [](char c) { return c > 0x20 && c < 0x7f; });
}

std::string Truncated(const std::string& path, const std::string& what) {
  return path + ": " + what + " (truncated file)";
}

}  // namespace

// --- PayloadReader -------------------------------------------------------------------------------

Status PayloadReader::Read(void* out, size_t size, const char* field) {
  if (size > remaining()) {
    return Error(field, "needs " + std::to_string(size) + " bytes, " + std::to_string(remaining()) +
                            " left in the chunk");
  }
  if (size > 0) std::memcpy(out, data_.data() + position_, size);
  position_ += size;
  return Status::Ok();
}

Status PayloadReader::GetCount(uint64_t* count, size_t min_item_bytes, const char* field) {
  LONGMAP_RETURN_IF_ERROR(Get(count, field));
  if (*count > remaining() / std::max<size_t>(min_item_bytes, 1)) {
    return Error(field, "count " + std::to_string(*count) + " of items of at least " +
                            std::to_string(min_item_bytes) + " bytes does not fit in the " +
                            std::to_string(remaining()) + " bytes left in the chunk");
  }
  return Status::Ok();
}

Status PayloadReader::GetString(std::string* s, const char* field) {
  uint32_t size = 0;
  LONGMAP_RETURN_IF_ERROR(Get(&size, field));
  const uint8_t* bytes = nullptr;
  LONGMAP_RETURN_IF_ERROR(Take(size, field, &bytes));
  s->assign(reinterpret_cast<const char*>(bytes), size);
  return Status::Ok();
}

Status PayloadReader::GetFlag(bool* flag, const char* field) {
  uint8_t value = 0;
  LONGMAP_RETURN_IF_ERROR(Get(&value, field));
  if (value > 1) return Error(field, "flag " + std::to_string(value) + ", expected 0 or 1");
  *flag = value == 1;
  return Status::Ok();
}

Status PayloadReader::Take(size_t size, const char* field, const uint8_t** out) {
  if (size > remaining()) {
    return Error(field, "needs " + std::to_string(size) + " bytes, " + std::to_string(remaining()) +
                            " left in the chunk");
  }
  *out = data_.data() + position_;
  position_ += size;
  return Status::Ok();
}

Status PayloadReader::Finish() const {
  if (AtEnd()) return Status::Ok();
  return Corrupt(Prefix() + std::to_string(remaining()) + " trailing bytes");
}

Status PayloadReader::Error(const char* field, const std::string& message) const {
  return Corrupt(Prefix() + "field '" + field + "': " + message);
}

// --- ContainerWriter -----------------------------------------------------------------------------

Expected<ContainerWriter> ContainerWriter::Open(const std::string& path, const ContainerFormat& format) {
  LONGMAP_ASSIGN_OR_RETURN(AtomicFileWriter file, AtomicFileWriter::Open(path));
  ContainerWriter writer(std::move(file));
  std::array<char, kHeaderBytes> header{};
  std::memcpy(header.data(), format.magic, 8);
  std::memcpy(header.data() + 8, &format.version, 4);
  const uint32_t crc = Crc(0, header.data(), 12);
  std::memcpy(header.data() + 12, &crc, 4);
  LONGMAP_RETURN_IF_ERROR(writer.file_.Write(header.data(), header.size()));
  writer.offset_ = kHeaderBytes;
  return writer;
}

Status ContainerWriter::WriteChunk(std::string_view name, std::span<const uint8_t> payload) {
  LONGMAP_CHECK(ValidName(name) && name != kEndName, "container: invalid chunk name '" + std::string(name) + "'");
  return WriteChunkUnchecked(name, payload);
}

Status ContainerWriter::WriteChunkUnchecked(std::string_view name, std::span<const uint8_t> payload) {
  static constexpr std::array<char, kContainerAlignment> kZeros{};
  const uint64_t header_offset = NextChunkHeader(offset_);
  LONGMAP_RETURN_IF_ERROR(file_.Write(kZeros.data(), header_offset - offset_));
  std::array<char, kChunkHeaderBytes> header{};
  std::memcpy(header.data(), name.data(), name.size());
  const uint64_t size = payload.size();
  std::memcpy(header.data() + kChunkNameBytes, &size, 8);
  uint32_t crc = Crc(0, header.data(), kChunkCrcOffset);
  crc = Crc(crc, payload.data(), payload.size());
  std::memcpy(header.data() + kChunkCrcOffset, &crc, 4);
  LONGMAP_RETURN_IF_ERROR(file_.Write(header.data(), header.size()));
  LONGMAP_RETURN_IF_ERROR(file_.Write(payload.data(), payload.size()));
  offset_ = header_offset + kChunkHeaderBytes + size;
  ++num_chunks_;
  return Status::Ok();
}

Status ContainerWriter::Commit() {
  const uint64_t count = num_chunks_;
  LONGMAP_RETURN_IF_ERROR(
      WriteChunkUnchecked(kEndName, {reinterpret_cast<const uint8_t*>(&count), sizeof(count)}));
  return file_.Commit();
}

// --- ContainerReader -----------------------------------------------------------------------------

Expected<ContainerReader> ContainerReader::Open(const std::string& path, const ContainerFormat& format,
                                                MappedFile::Access access) {
  LONGMAP_ASSIGN_OR_RETURN(std::shared_ptr<const MappedFile> file,
                           MappedFile::Open(path, access, std::string(format.description) + " file"));
  const uint8_t* data = file->data();
  const uint64_t size = file->size();
  if (size < kHeaderBytes) {
    return Corrupt(Truncated(path, std::to_string(size) + " bytes, too short for a " +
                                       format.description + " file header"));
  }
  if (std::memcmp(data, format.magic, 8) != 0) {
    return ParseError(path + ": not a " + format.description + " file (wrong magic)");
  }
  uint32_t version = 0;
  uint32_t header_crc = 0;
  std::memcpy(&version, data + 8, 4);
  std::memcpy(&header_crc, data + 12, 4);
  if (Crc(0, data, 12) != header_crc) return Corrupt(path + ": header checksum mismatch (corrupt file)");
  if (version != format.version) {
    return Unsupported(path + ": " + format.description + " version " + std::to_string(version) +
                       " not supported, this build reads version " + std::to_string(format.version));
  }

  std::vector<ChunkInfo> chunks;
  uint64_t end = kHeaderBytes;  // of the previous chunk
  while (true) {
    if (end == size) return Corrupt(Truncated(path, "no end chunk after offset " + std::to_string(end)));
    const uint64_t at = NextChunkHeader(end);
    if (at > size || size - at < kChunkHeaderBytes) {
      return Corrupt(Truncated(path, std::to_string(size - end) + " bytes at offset " + std::to_string(end) +
                                         ", too few for a chunk header"));
    }
    if (std::any_of(data + end, data + at, [](uint8_t b) { return b != 0; })) {
      return Corrupt(path + ": non-zero padding before the chunk at offset " + std::to_string(at) +
                     " (corrupt file)");
    }
    ChunkInfo chunk;
    const char* name = reinterpret_cast<const char*>(data + at);
    chunk.name.assign(name, strnlen(name, kChunkNameBytes));
    chunk.header_offset = at;
    chunk.payload_offset = at + kChunkHeaderBytes;
    uint32_t reserved = 0;
    std::memcpy(&chunk.payload_bytes, data + at + kChunkNameBytes, 8);
    std::memcpy(&reserved, data + at + kChunkNameBytes + 8, 4);
    std::memcpy(&chunk.crc, data + at + kChunkCrcOffset, 4);
    const bool padded = std::all_of(name + chunk.name.size(), name + kChunkNameBytes, [](char c) { return c == 0; });
    if (!ValidName(chunk.name) || !padded || reserved != 0) {
      return Corrupt(path + ": chunk at offset " + std::to_string(at) + ": not a chunk header (corrupt file)");
    }
    const std::string where = path + ": chunk '" + chunk.name + "' at offset " + std::to_string(at);
    if (chunk.payload_bytes > size - chunk.payload_offset) {
      return Corrupt(where + ": " + std::to_string(chunk.payload_bytes) + " bytes run past the end of the " +
                     std::to_string(size) + "-byte file (truncated file)");
    }
    end = chunk.payload_offset + chunk.payload_bytes;
    if (chunk.name != kEndName) {
      chunks.push_back(std::move(chunk));
      continue;
    }
    uint64_t count = 0;
    if (chunk.payload_bytes != sizeof(count) ||
        Crc(Crc(0, data + at, kChunkCrcOffset), data + chunk.payload_offset, sizeof(count)) != chunk.crc) {
      return Corrupt(where + ": checksum mismatch (corrupt file)");
    }
    std::memcpy(&count, data + chunk.payload_offset, sizeof(count));
    if (count != chunks.size()) {
      return Corrupt(where + ": counts " + std::to_string(count) + " chunks before it, the file has " +
                     std::to_string(chunks.size()) + " (corrupt file)");
    }
    if (end != size) {
      return Corrupt(path + ": " + std::to_string(size - end) + " bytes after the end chunk (corrupt file)");
    }
    return ContainerReader(std::move(file), std::move(chunks));
  }
}

std::string ContainerReader::Where(size_t i) const {
  return path() + ": chunk '" + chunks_[i].name + "' at offset " + std::to_string(chunks_[i].header_offset);
}

Expected<std::span<const uint8_t>> ContainerReader::Payload(size_t i) const {
  LONGMAP_CHECK(i < chunks_.size(), "container: chunk index out of range");
  const ChunkInfo& chunk = chunks_[i];
  file_->Prefetch(chunk.payload_offset, chunk.payload_bytes);
  const uint8_t* header = file_->data() + chunk.header_offset;
  const uint8_t* payload = file_->data() + chunk.payload_offset;
  if (Crc(Crc(0, header, kChunkCrcOffset), payload, chunk.payload_bytes) != chunk.crc) {
    return Corrupt(Where(i) + ": checksum mismatch (corrupt file)");
  }
  return std::span<const uint8_t>(payload, chunk.payload_bytes);
}

Expected<PayloadReader> ContainerReader::Fields(size_t i) const {
  LONGMAP_ASSIGN_OR_RETURN(const std::span<const uint8_t> payload, Payload(i));
  return PayloadReader(payload, Where(i));
}

Status ContainerReader::VerifyAll() const {
  for (size_t i = 0; i < chunks_.size(); ++i) {
    const Expected<std::span<const uint8_t>> payload = Payload(i);
    if (!payload.ok()) return payload.status();
  }
  return Status::Ok();
}

Expected<size_t> ContainerReader::Find(std::string_view name) const {
  size_t found = chunks_.size();
  for (size_t i = 0; i < chunks_.size(); ++i) {
    if (chunks_[i].name != name) continue;
    if (found != chunks_.size()) return Corrupt(Where(i) + ": a second chunk '" + std::string(name) + "'");
    found = i;
  }
  if (found == chunks_.size()) return Corrupt(path() + ": no chunk '" + std::string(name) + "'");
  return found;
}

void ContainerReader::Release(size_t i) const {
  file_->Release(chunks_[i].header_offset, kChunkHeaderBytes + chunks_[i].payload_bytes);
}

}  // namespace longmap::core
